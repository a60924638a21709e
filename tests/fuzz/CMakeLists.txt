# libFuzzer targets (added by tests/CMakeLists.txt with clang and -DWRI_FUZZ=ON). For coverage
# guidance the library itself must be instrumented: configure the fuzz build with
#   -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined"   (see .ci/run)
# Each target is a CTest entry labelled `fuzz` that runs for WRI_FUZZ_SECONDS (ctest -L fuzz);
# new inputs go to corpus/<target> in the build folder, crashes to artifacts/<target>/.
set(WRI_FUZZ_SECONDS 20 CACHE STRING "seconds each fuzz target runs under ctest")
set(cases ${PROJECT_SOURCE_DIR}/validation/cases)
foreach(name fuzz_csv fuzz_json fuzz_models)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE wri::calibration wri::core)
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_compile_definitions(${name} PRIVATE WRI_CASES_DIR="${cases}")
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}/)
  file(MAKE_DIRECTORY ${corpus} ${artifacts})
  if(name STREQUAL "fuzz_models")
    set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds/models)
  else()
    set(seeds ${cases})
  endif()
  add_test(NAME ${name}
           COMMAND ${name} -max_total_time=${WRI_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 -artifact_prefix=${artifacts} ${corpus} ${seeds})
  set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
