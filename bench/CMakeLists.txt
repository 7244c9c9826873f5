# hrc_bench: every bench/*.cpp in one Google Benchmark binary, one file per
# capability. Run it from a Release build; docs/performance.md has the command.
# Optional: without Google Benchmark (libbenchmark-dev) hrc builds without them.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "hrc: Google Benchmark not found: the benchmarks (bench/, hrc_bench) are skipped")
  return()
endif()
file(GLOB hrc_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(hrc_bench ${hrc_bench_sources})
target_link_libraries(hrc_bench PRIVATE hrc::hrc hrc::io benchmark::benchmark_main hrc_warnings)
if(HRC_WITH_GLPK)
  target_link_libraries(hrc_bench PRIVATE hrc::glpk)
endif()
target_compile_definitions(hrc_bench PRIVATE HRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
