# Google Benchmark suites (Debian libbenchmark-dev). Timings are not tests: the test suite
# only smoke-runs each binary once on its smallest shape (label "benchmark-smoke").
find_package(benchmark REQUIRED)
add_executable(bench_correlation correlation.cpp)
target_link_libraries(bench_correlation PRIVATE optimark::optimark optimark_dev_flags benchmark::benchmark)
target_compile_options(bench_correlation PRIVATE -O3)
if(OPTIMARK_BUILD_TESTS)
  add_test(NAME benchmarks.correlation.smoke
           COMMAND bench_correlation --benchmark_filter=markers:25/frames:600$ --benchmark_min_time=0.01)
  set_tests_properties(benchmarks.correlation.smoke PROPERTIES LABELS benchmark-smoke TIMEOUT 120)
endif()
