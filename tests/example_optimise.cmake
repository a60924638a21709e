# Installs the built wri into a scratch prefix, builds apps/examples against it with
# find_package(wri) (as a user's project would), and runs the design-optimisation example on the
# shipped catalogue isolator. Fails when any step fails or the example finds no feasible design.
file(REMOVE_RECURSE ${WORK})
foreach(step
    "${CMAKE_COMMAND};--install;${BIN};--prefix;${WORK}/prefix"
    "${CMAKE_COMMAND};-S;${SRC};-B;${WORK}/build;-DCMAKE_BUILD_TYPE=Release;-DCMAKE_PREFIX_PATH=${WORK}/prefix"
    "${CMAKE_COMMAND};--build;${WORK}/build;--target;optimise_design"
    "${WORK}/build/optimise_design;${SRC}/typeB-hardening.json")
  execute_process(COMMAND ${step} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${step}\n${out}\n${err}")
  endif()
endforeach()
if(NOT out MATCHES "optimum: [0-9]+ isolators")
  message(FATAL_ERROR "the example printed no optimum:\n${out}")
endif()
message(STATUS "optimise_design: ${out}")
