// Correlation throughput: the naive definition, Eigen GEMM and SYRK, OpenBLAS SYRK and the
// optimised SIMD kernel, in one binary so that one run compares them; plus the matrix-free
// layout of dense captures. Each correlation call computes a region's three per-axis
// correlation matrices (means, centring, products, normalise) from [N, M] position matrices.
//
//   ./bench_correlation --benchmark_filter='markers:141/frames:6000'
//   ./bench_correlation --benchmark_filter='-BM_CorrelationNaive.*/markers:2048'   # skip ~25-55 s/it
//   ./bench_correlation --benchmark_filter=BM_LayoutMatrixFree
//
// Families: BM_CorrelationNaive (NaiveFullCovariance: the textbook loop, every entry its own
// dot product, as measured in docs/perf-notes.md), BM_CorrelationNaiveTriangle
// (NaiveCovariance, the test reference: one triangle, half the work), BM_CorrelationEigenGemm (Xc^T Xc), BM_CorrelationEigenSyrk
// (RankUpdateCovariance), BM_CorrelationOpenBLAS (cblas_?syrk, one thread, when OpenBLAS was
// found), BM_CorrelationOptimized (SimdCovariance, fused three-axis path), each <double> and
// <float>; BM_LayoutOptimizer<RankUpdateCovariance> and <SimdCovariance> (the whole
// LayoutOptimizer run with each kernel, synthesize_dense, one region, double, stride 1);
// BM_LayoutMatrixFree (synthesize_dense + matrix-free layout, double, stride 1).
//
// Counters: GFLOPs = 6 * M^2 * N per call (three axes, full M x M products, two flops per
// multiply-add) as a rate; bytes = the input read once per call.
//
// OpenBLAS: Debian's 0.3.21 does not recognise Sapphire Rapids and picks its oldest kernel;
// it reads OPENBLAS_CORETYPE when the shared library is loaded, before main. So main() sets
// OPENBLAS_CORETYPE=SkylakeX (when the CPU has AVX-512 and the variable is unset) and re-execs
// itself once; the kernel that ran is printed and stored in the JSON context as
// "openblas_core". Set OPENBLAS_CORETYPE yourself to override.
#include <benchmark/benchmark.h>

#include <optimark/correlation.hpp>
#include <optimark/covariance.hpp>
#include <optimark/layout.hpp>
#include <optimark/sample.hpp>
#include <optimark/fast/simd_covariance.hpp>
#include <optimark/synth/dense.hpp>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

#ifdef OPTIMARK_HAVE_OPENBLAS
#include <cblas.h>
#endif

namespace {

/// A region sample of `m` markers over `n` frames: smooth shared motions plus noise, offset
/// far from the origin like real millimetre coordinates. Fixed seed: same input every run.
template <typename Scalar>
optimark::RegionSample<Scalar> make_sample(optimark::Index m, optimark::Index n) {
  std::uint64_t s = 0x5eed;
  auto uniform = [&s]() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return double(s >> 11) * (1.0 / 9007199254740992.0);
  };
  optimark::RegionSample<Scalar> sample;
  for (auto& axis : sample.axis) {
    axis.resize(n, m);
    for (optimark::Index j = 0; j < m; ++j) {
      const double offset = 1000 * uniform(), gain = uniform(), phase = 6.283 * uniform();
      for (optimark::Index t = 0; t < n; ++t)
        axis(t, j) = Scalar(offset + 10 * gain * std::sin(0.01 * double(t) + phase) + uniform());
    }
  }
  return sample;
}

/// Centre once into a kept workspace, then C = Xc^T Xc / N as a general product (both
/// triangles computed).
struct EigenGemmCovariance {
  template <typename Derived>
  void compute(const Eigen::MatrixBase<Derived>& X, optimark::Matrix<typename Derived::Scalar>& C) {
    using Scalar = typename Derived::Scalar;
    auto& xc = workspace<Scalar>();
    const Eigen::VectorXd mean = optimark::detail::column_means(X);
    xc.resize(X.rows(), X.cols());
    for (optimark::Index j = 0; j < X.cols(); ++j) xc.col(j) = X.col(j).array() - Scalar(mean(j));
    C.noalias() = xc.transpose() * xc;
    C /= Scalar(X.rows());
  }
  template <typename Scalar>
  optimark::Matrix<Scalar>& workspace() {
    if constexpr (std::is_same<Scalar, float>::value) return f_;
    else return d_;
  }
  optimark::Matrix<float> f_;
  optimark::Matrix<double> d_;
};

#ifdef OPTIMARK_HAVE_OPENBLAS
/// Centre once, then cblas_?syrk (upper triangle), mirrored. One OpenBLAS thread.
struct OpenBlasCovariance {
  template <typename Derived>
  void compute(const Eigen::MatrixBase<Derived>& X, optimark::Matrix<typename Derived::Scalar>& C) {
    using Scalar = typename Derived::Scalar;
    const optimark::Index n = X.rows(), m = X.cols();
    const Eigen::VectorXd mean = optimark::detail::column_means(X);
    auto& xc = workspace<Scalar>();
    xc.resize(n, m);
    for (optimark::Index j = 0; j < m; ++j) xc.col(j) = X.col(j).array() - Scalar(mean(j));
    C.resize(m, m);
    const Scalar alpha = Scalar(1) / Scalar(n);
    if constexpr (std::is_same<Scalar, float>::value)
      cblas_ssyrk(CblasColMajor, CblasUpper, CblasTrans, int(m), int(n), alpha, xc.data(), int(n), 0.0f,
                  C.data(), int(m));
    else
      cblas_dsyrk(CblasColMajor, CblasUpper, CblasTrans, int(m), int(n), alpha, xc.data(), int(n), 0.0,
                  C.data(), int(m));
    C.template triangularView<Eigen::StrictlyLower>() = C.transpose();
  }
  template <typename Scalar>
  optimark::Matrix<Scalar>& workspace() {
    if constexpr (std::is_same<Scalar, float>::value) return f_;
    else return d_;
  }
  optimark::Matrix<float> f_;
  optimark::Matrix<double> d_;
};
#endif

template <typename Scalar, typename Kernel>
void run(benchmark::State& state, Kernel kernel = Kernel()) {
  const optimark::Index m = state.range(0), n = state.range(1);
  const auto sample = make_sample<Scalar>(m, n);
  for (auto _ : state) {
    auto r = optimark::pearson_per_axis(sample, kernel);
    benchmark::DoNotOptimize(r[0].data());
    benchmark::DoNotOptimize(r[2].data());
    benchmark::ClobberMemory();
  }
  const double flops = 6.0 * double(m) * double(m) * double(n);
  state.counters["GFLOPs"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(3 * m * n) * int64_t(sizeof(Scalar)));
  state.SetItemsProcessed(int64_t(state.iterations()));
}

/// The textbook loop (docs/perf-notes.md's "naive scalar loop": both triangles, no symmetry).
template <typename Scalar>
void BM_CorrelationNaive(benchmark::State& state) {
  run<Scalar, optimark::NaiveFullCovariance>(state);
}
/// The test reference: the same scalar loop over one triangle, mirrored (half the work).
template <typename Scalar>
void BM_CorrelationNaiveTriangle(benchmark::State& state) {
  run<Scalar, optimark::NaiveCovariance>(state);
}
template <typename Scalar>
void BM_CorrelationEigenGemm(benchmark::State& state) {
  run<Scalar, EigenGemmCovariance>(state);
}
template <typename Scalar>
void BM_CorrelationEigenSyrk(benchmark::State& state) {
  run<Scalar, optimark::RankUpdateCovariance>(state);
}
#ifdef OPTIMARK_HAVE_OPENBLAS
template <typename Scalar>
void BM_CorrelationOpenBLAS(benchmark::State& state) {
  run<Scalar, OpenBlasCovariance>(state);
}
#endif
template <typename Scalar>
void BM_CorrelationOptimized(benchmark::State& state) {
  run<Scalar, optimark::SimdCovariance>(state);
}

/// The optimised kernel with a team of state.range(2) threads (`--threads` of the tool), timed
/// on the wall clock: the team's threads are not the caller's CPU time. The row with 1 thread
/// is the baseline of the same binary (goal: 2 threads >= 1.8x one at 2048 x 6000).
template <typename Scalar>
void BM_CorrelationOptimizedThreads(benchmark::State& state) {
  run<Scalar>(state, optimark::SimdCovariance(int(state.range(2))));
}

/// LayoutOptimizer's whole run (sample, correlate, cluster) with kernel `Kernel`, on one region
/// of synthesize_dense(m, n) at stride 1 (N = n): what the product's default kernel buys in
/// the layout, not only in the product. The capture is generated once, outside the timing.
template <typename Kernel>
void BM_LayoutOptimizer(benchmark::State& state) {
  const optimark::Index m = state.range(0), n = state.range(1);
  const optimark::Capture capture = optimark::synthesize_dense(m, n, 7);
  const optimark::RegionMap regions = optimark::RegionMap::single(capture);
  optimark::LayoutParameters params;
  params.stride = 1;
  const optimark::LayoutOptimizer<double, optimark::PearsonSum, optimark::SeedClustering, Kernel> optimizer(params);
  std::size_t count = 0;
  for (auto _ : state) {
    const optimark::LayoutResult result = optimizer.run(capture, regions);
    count = result.layout.size();
    benchmark::DoNotOptimize(result.layout.data());
  }
  state.counters["layout_markers"] = double(count);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(3 * m * n) * int64_t(sizeof(double)));
}

/// The matrix-free layout of a dense synthetic capture (stride 1: N = frames), one region of
/// all markers. The capture is generated once, outside the timing.
void BM_LayoutMatrixFree(benchmark::State& state) {
  const optimark::Index m = state.range(0), n = state.range(1);
  const optimark::Capture capture = optimark::synthesize_dense(m, n, 7);
  const optimark::RegionMap regions = optimark::RegionMap::single(capture);
  optimark::LayoutParameters params;
  params.stride = 1;
  params.matrix_free_threshold = 1000;  // the smoke size (2000) takes the same path
  std::size_t count = 0;
  for (auto _ : state) {
    const optimark::LayoutResult result = optimark::compute_layout(capture, regions, params);
    count = result.layout.size();
    benchmark::DoNotOptimize(result.layout.data());
  }
  state.counters["layout_markers"] = double(count);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(3 * m * n) * int64_t(sizeof(double)));
}

void shapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"markers", "frames"});
  for (int64_t m : {25, 56, 141, 512, 2048})
    for (int64_t n : {600, 6000}) b->Args({m, n});
  b->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK_TEMPLATE(BM_CorrelationNaive, double)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationNaive, float)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationNaiveTriangle, double)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationNaiveTriangle, float)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationEigenGemm, double)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationEigenGemm, float)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationEigenSyrk, double)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationEigenSyrk, float)->Apply(shapes);
#ifdef OPTIMARK_HAVE_OPENBLAS
BENCHMARK_TEMPLATE(BM_CorrelationOpenBLAS, double)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationOpenBLAS, float)->Apply(shapes);
#endif
BENCHMARK_TEMPLATE(BM_CorrelationOptimized, double)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationOptimized, float)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationOptimizedThreads, double)
    ->ArgNames({"markers", "frames", "threads"})
    ->Args({25, 600, 2})  // smoke size
    ->ArgsProduct({{141, 2048}, {6000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_LayoutOptimizer, optimark::RankUpdateCovariance)
    ->ArgNames({"markers", "frames"})
    ->Args({25, 600})  // smoke size
    ->Args({141, 6000})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_LayoutOptimizer, optimark::SimdCovariance)
    ->ArgNames({"markers", "frames"})
    ->Args({25, 600})
    ->Args({141, 6000})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutMatrixFree)
    ->ArgNames({"markers", "frames"})
    ->Args({2000, 200})      // smoke size
    ->Args({10000, 1000})
    ->Args({100000, 1000})   // 2.4 GB of input
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

int main(int argc, char** argv) {
#ifdef OPTIMARK_HAVE_OPENBLAS
  // OpenBLAS reads OPENBLAS_CORETYPE when it is loaded (before main): set it and re-exec once.
  if (std::getenv("OPENBLAS_CORETYPE") == nullptr && __builtin_cpu_supports("avx512f")) {
    ::setenv("OPENBLAS_CORETYPE", "SkylakeX", 1);
    ::execv("/proc/self/exe", argv);  // returns only on failure: carry on with the default
  }
  openblas_set_num_threads(1);
  const std::string core = openblas_get_corename();
  std::fprintf(stderr, "OpenBLAS kernel: %s (OPENBLAS_CORETYPE=%s)\n", core.c_str(),
               std::getenv("OPENBLAS_CORETYPE") ? std::getenv("OPENBLAS_CORETYPE") : "unset");
  benchmark::AddCustomContext("openblas_core", core);
#endif
  benchmark::AddCustomContext("simd_isa", optimark::simd::isa_name(optimark::SimdCovariance().isa()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
