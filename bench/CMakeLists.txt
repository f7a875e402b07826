# Microbenchmarks (Google Benchmark from Debian's libbenchmark-dev, found with find_package;
# nothing fetched). One executable per bench_<concept>.cpp; run them with `make bench`, which
# also runs bench_python.py and writes bench/RESULTS.md. Benchmarks print figures and assert
# nothing about timings.
find_package(benchmark REQUIRED)

file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source ${bench_sources})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE auvtrack::auvtrack auvtrack_warnings benchmark::benchmark_main)
endforeach()

# The SIMD lanes against the scalar batch (cpp/lanes).
target_link_libraries(bench_lanes PRIVATE auvtrack_lanes)

# Driver for valgrind --tool=callgrind instruction counts (see profile_closed_loop.cpp). Built
# with debug info so that callgrind_annotate can attribute costs to source lines.
add_executable(profile_closed_loop profile_closed_loop.cpp)
target_link_libraries(profile_closed_loop PRIVATE auvtrack::auvtrack auvtrack_warnings)
target_compile_options(profile_closed_loop PRIVATE -g)
