# Google Benchmark suite: one executable per bench_*.cpp, linked with every wri library.
# Run e.g.  bench/bench_iterative --benchmark_out=iterative.json --benchmark_out_format=json
# (bench/README.md lists the cases and their goals).
file(GLOB WRI_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(file ${WRI_BENCH_SOURCES})
  get_filename_component(name ${file} NAME_WE)
  add_executable(${name} ${file})
  target_link_libraries(${name} PRIVATE wri::core wri::iterative wri::hbm wri::ruzicka wri::validation benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE WRI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
endforeach()
