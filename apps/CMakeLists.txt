# The wri program: main.cpp plus one cmd_*.cpp per subcommand (each registers itself).
file(GLOB WRI_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(wri main.cpp plot.cpp ${WRI_COMMAND_SOURCES})
target_link_libraries(wri PRIVATE wri::core wri::iterative wri::hbm wri::ruzicka wri::validation
                                  CLI11::CLI11 fmt::fmt)
target_compile_options(wri PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
install(TARGETS wri RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# C++ API example (apps/examples/; its own CMakeLists.txt builds it against an installed wri).
add_executable(wri_example_peak_transmissibility examples/peak_transmissibility.cpp)
target_link_libraries(wri_example_peak_transmissibility PRIVATE wri::iterative)
