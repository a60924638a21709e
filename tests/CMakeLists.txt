# One executable and one CTest entry per test_*.cpp file, linking the wri modules it includes.
file(GLOB WRI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The shared numerical tools are below every solver: their tests link wri::core only.
list(FILTER WRI_TEST_SOURCES EXCLUDE REGEX "/test_numerics\\.cpp$")
wri_add_test_file(${CMAKE_CURRENT_SOURCE_DIR}/test_numerics.cpp LIBS wri::core NLopt::nlopt)
foreach(file ${WRI_TEST_SOURCES})
  wri_add_test_file(${file} LIBS fmt::fmt SOLVERS iterative hbm ruzicka random modal transient structure)
endforeach()
# The calibration engine's failure records, from real NLopt runs.
target_link_libraries(test_calibration_engine PRIVATE NLopt::nlopt)
# Hill's method checked against Eigen's eigenvalues of the whole quadratic problem (header-only).
target_link_libraries(test_hbm_samples PRIVATE Eigen3::Eigen)
# The carrier's linear limit checked against Eigen's complex LU of the same equations.
target_link_libraries(test_hbm_carrier PRIVATE Eigen3::Eigen)
# The rigid body's random response checked against a dense quadrature of Eigen's 6 x 6 solves.
target_link_libraries(test_random_body PRIVATE Eigen3::Eigen)
# wri::structure's tests compare with Eigen's dense solvers (structure_fe.hpp builds the meshes).
foreach(t test_structure test_cross_structure_modal)
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE Eigen3::Eigen)
  endif()
endforeach()

# find_package(wri) from an installed tree, linking wri::core (install_and_run.cmake).
add_test(NAME package_config
         COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/package_consumer
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/package_consumer -DEXE=consumer
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_run.cmake)

# apps/examples/optimise_design.cpp built against the installed package (find_package(wri)) and run
# on the shipped catalogue isolator; it must find a feasible design.
add_test(NAME example_optimise
         COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}/apps/examples
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/example_optimise -DTARGET=optimise_design -DEXE=optimise_design
                 -DARGS=${PROJECT_SOURCE_DIR}/apps/examples/typeB-hardening.json "-DEXPECT=optimum: [0-9]+ isolators"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_run.cmake)

# The seed study of wri calibrate (tests/study/calibration_seeds.cpp): minutes per run, so not a
# CTest entry; built with the benchmarks (WRI_BUILD_BENCH, on by default) so that it cannot rot,
# run by hand (docs/calibration.md). The sanitized CI build, which skips the benchmarks, skips it too.
if(WRI_BUILD_BENCH)
  add_executable(calibration_seeds study/calibration_seeds.cpp)
  target_link_libraries(calibration_seeds PRIVATE wri::calibration wri::core fmt::fmt)
endif()

# libFuzzer targets for the readers and the models (tests/fuzz): clang and -DWRI_FUZZ=ON.
option(WRI_FUZZ "build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(WRI_FUZZ)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_subdirectory(fuzz)
  else()
    message(WARNING "WRI_FUZZ=ON needs clang (-DCMAKE_CXX_COMPILER=clang++): the fuzz targets are not built")
  endif()
endif()

# tools/cluster/ (docs/cluster.md): shards merged equal one run byte for byte; the merge refuses a
# missing or duplicated case; GNU parallel (the real one when installed, and always the stub) and a
# Slurm job array (a stub sbatch running the tasks here, and a real single-node Slurm that the test
# starts when it runs as root on a machine with slurmctld, slurmd and munge; skipped otherwise)
# rerun only the failed shards.
if(TARGET wri)
  find_program(WRI_BASH bash)
  foreach(part merge parallel parallel_stub slurm slurm_real)
    string(REPLACE "_stub" "" what ${part})
    string(REPLACE "_" "-" what ${what})
    add_test(NAME test_cluster_${part} COMMAND ${WRI_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/cluster/test_cluster.sh ${what})
    set(env "WRI_BINARY=$<TARGET_FILE:wri>")
    if(part STREQUAL "parallel_stub")
      list(APPEND env "WRI_TEST_STUB_PARALLEL=1")
    endif()
    set_tests_properties(test_cluster_${part} PROPERTIES ENVIRONMENT "${env}" SKIP_RETURN_CODE 77)
  endforeach()
endif()
