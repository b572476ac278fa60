# Google Benchmark suites (Debian libbenchmark-dev). Timings are not tests: the test suite
# only smoke-runs each binary once on its smallest shape (label "benchmark-smoke").
find_package(benchmark REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)  # bench_pipeline writes the layout report
add_executable(bench_correlation correlation.cpp)
target_link_libraries(bench_correlation PRIVATE optimark::optimark optimark_dev_flags benchmark::benchmark)
target_compile_options(bench_correlation PRIVATE -O3)

# OpenBLAS (Debian libopenblas-dev) for BM_CorrelationOpenBLAS; skipped when absent.
find_library(OPTIMARK_OPENBLAS_LIBRARY NAMES openblas)
find_path(OPTIMARK_OPENBLAS_INCLUDE_DIR cblas.h
          PATH_SUFFIXES x86_64-linux-gnu/openblas-pthread openblas-pthread openblas)
if(OPTIMARK_OPENBLAS_LIBRARY AND OPTIMARK_OPENBLAS_INCLUDE_DIR)
  message(STATUS "bench_correlation: OpenBLAS ${OPTIMARK_OPENBLAS_LIBRARY}")
  # SYSTEM: its cblas.h uses C99 _Complex, which clang flags under -Wpedantic.
  target_include_directories(bench_correlation SYSTEM PRIVATE ${OPTIMARK_OPENBLAS_INCLUDE_DIR})
  target_link_libraries(bench_correlation PRIVATE ${OPTIMARK_OPENBLAS_LIBRARY})
  target_compile_definitions(bench_correlation PRIVATE OPTIMARK_HAVE_OPENBLAS=1)
else()
  message(STATUS "bench_correlation: OpenBLAS not found, BM_CorrelationOpenBLAS not built")
endif()

# Layout selection: the conditional-variance optimiser against greedy.
add_executable(bench_select select.cpp)
target_link_libraries(bench_select PRIVATE optimark::optimark optimark_dev_flags optimark_svd_instance
                      benchmark::benchmark)
target_compile_options(bench_select PRIVATE -O3)

# The product's path end to end, beside its parts; automatic stabilisation on dense captures.
add_executable(bench_pipeline pipeline.cpp)
target_link_libraries(bench_pipeline PRIVATE optimark::optimark optimark_dev_flags benchmark::benchmark
                      nlohmann_json::nlohmann_json)
target_compile_options(bench_pipeline PRIVATE -O3)

# Peak-memory driver for automatic stabilisation: run it under /usr/bin/time -v.
add_executable(bench_stabilize_rss bench_stabilize_rss.cpp)
target_link_libraries(bench_stabilize_rss PRIVATE optimark::optimark optimark_dev_flags)
target_compile_options(bench_stabilize_rss PRIVATE -O3)

# Peak-memory driver for the matrix-free layout: run it under /usr/bin/time -v.
add_executable(bench_select_rss bench_select_rss.cpp)
target_link_libraries(bench_select_rss PRIVATE optimark::optimark optimark_dev_flags optimark_svd_instance)
target_compile_options(bench_select_rss PRIVATE -O3)

add_executable(bench_matrix_free_rss bench_matrix_free_rss.cpp)
target_link_libraries(bench_matrix_free_rss PRIVATE optimark::optimark optimark_dev_flags)
target_compile_options(bench_matrix_free_rss PRIVATE -O3)

if(OPTIMARK_BUILD_TESTS)
  add_test(NAME benchmarks.correlation.smoke
           COMMAND bench_correlation "--benchmark_filter=markers:25/frames:600(/threads:2/real_time|/iterations:1/manual_time)?$"
                   --benchmark_min_time=0.01)
  add_test(NAME benchmarks.matrix_free.smoke
           COMMAND bench_correlation --benchmark_filter=BM_LayoutMatrixFree/markers:2000/frames:200/
                   --benchmark_min_time=0.01)
  add_test(NAME benchmarks.matrix_free_rss.smoke COMMAND bench_matrix_free_rss 3000 67 3 face4d 20)
  add_test(NAME benchmarks.select.smoke
           COMMAND bench_select --benchmark_filter=markers:41/ --benchmark_min_time=0.01)
  add_test(NAME benchmarks.pipeline.smoke
           COMMAND bench_pipeline "--benchmark_filter=builtin-c3d|BM_StabilizeAuto/markers:141/"
                   --benchmark_min_time=0.01)
  add_test(NAME benchmarks.stabilize_rss.smoke COMMAND bench_stabilize_rss 2000 30 auto)
  add_test(NAME benchmarks.select_rss.smoke COMMAND bench_select_rss 2500 30 10 optimized)
  set_tests_properties(benchmarks.correlation.smoke benchmarks.matrix_free.smoke
                       benchmarks.matrix_free_rss.smoke benchmarks.pipeline.smoke
                       benchmarks.stabilize_rss.smoke benchmarks.select.smoke benchmarks.select_rss.smoke PROPERTIES LABELS benchmark-smoke TIMEOUT 120)
endif()
