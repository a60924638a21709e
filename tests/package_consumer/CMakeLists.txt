# A project outside wri that finds the installed package and links wri::core and wri::modal (built by a test).
cmake_minimum_required(VERSION 3.20)
project(wri_package_consumer CXX)
find_package(wri REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE wri::core wri::modal)
