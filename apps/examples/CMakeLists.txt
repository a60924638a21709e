# The C++ API examples, built against an installed wri:
#   cmake -S apps/examples -B build-examples -DCMAKE_PREFIX_PATH=/where/wri/is/installed
#   cmake --build build-examples
cmake_minimum_required(VERSION 3.20)
project(wri_examples LANGUAGES CXX)
find_package(wri REQUIRED)
add_executable(peak_transmissibility peak_transmissibility.cpp)
target_link_libraries(peak_transmissibility PRIVATE wri::iterative)
# The design optimisation of `wri optimise` (optimise-typeB.json) in the C++ API, with NLopt.
find_package(NLopt REQUIRED)
add_executable(optimise_design optimise_design.cpp)
target_link_libraries(optimise_design PRIVATE wri::iterative NLopt::nlopt)
