# Installs the built wri (BIN) into a scratch prefix WORK/prefix, configures and builds the project
# SRC against it with find_package(wri) as a user's project would, runs WORK/build/EXE with ARGS
# ('|'-separated; add_test would split a ';' list) and, when EXPECT (a regular expression) is
# given, requires the program's output to match it. TARGET limits the build to one target.
# Used by the package_config (tests/package_consumer) and example_optimise (apps/examples) tests.
foreach(var BIN SRC WORK EXE)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_and_run.cmake: -D${var}=... is required")
  endif()
endforeach()
string(REPLACE "|" ";" args "${ARGS}")
set(build_step "${CMAKE_COMMAND};--build;${WORK}/build")
if(DEFINED TARGET)
  list(APPEND build_step --target ${TARGET})
endif()
file(REMOVE_RECURSE ${WORK})
foreach(step
    "${CMAKE_COMMAND};--install;${BIN};--prefix;${WORK}/prefix"
    "${CMAKE_COMMAND};-S;${SRC};-B;${WORK}/build;-DCMAKE_BUILD_TYPE=Release;-DCMAKE_PREFIX_PATH=${WORK}/prefix"
    "${build_step}"
    "${WORK}/build/${EXE};${args}")
  execute_process(COMMAND ${step} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${step}\n${out}\n${err}")
  endif()
endforeach()
if(DEFINED EXPECT AND NOT out MATCHES "${EXPECT}")
  message(FATAL_ERROR "${EXE} printed nothing matching '${EXPECT}':\n${out}")
endif()
message(STATUS "${EXE}: ${out}")
