# cmake --install of the build into a fresh prefix, then `import wri` from
# PREFIX/lib/python3/dist-packages and one sweep (docs/python.md "Build, test, install").
# -DBIN=build folder -DWORK=scratch folder -DPYTHON=interpreter -DCASE=system file
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BIN} --prefix ${WORK}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
set(ENV{PYTHONPATH} ${WORK}/prefix/lib/python3/dist-packages)
execute_process(COMMAND ${PYTHON} ${CMAKE_CURRENT_LIST_DIR}/installed_check.py
  ${WORK}/prefix ${CASE}
  WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "import wri from the installed prefix failed (${rc}): ${out}${err}")
endif()
message(STATUS "${out}")
