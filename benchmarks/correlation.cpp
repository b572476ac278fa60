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
// dot product, as measured in ../shared/docs/perf-notes.md), BM_CorrelationNaiveTriangle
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
// The FMA peak: one core's fused multiply-add rate (16 independent chains of the widest
// vectors this CPU has, AVX-512 or AVX2). main() measures it before the benchmarks, prints it
// and stores it in the context ("fma_peak_gflops_double", "_float"); every correlation row
// measures it again right after its own timing, in its own precision ("fma_peak_gflops"), and
// its "peak_fraction" is its rate counting the triangle's flops (3 axes x M (M + 1) / 2 entries
// x N x 2, what a symmetric product must do) over that adjacent peak. Why beside each row: on
// a shared host the rate moves during a run (one run's start measured 73.2 GFLOP/s double, and
// by it a later row read 107 %), and a row and its peak must be timed under the same load.
//
// OpenBLAS: it reads OPENBLAS_CORETYPE when the shared library is loaded, before main, and a
// machine may set it to an older core than the CPU runs (this one: Haswell, AVX2, on an
// AVX-512 CPU; and Debian's 0.3.21 does not recognise Sapphire Rapids at all). The baseline
// must be OpenBLAS at its best, so main() re-execs itself once under the best core type this
// CPU supports (SkylakeX with AVX-512, Haswell with AVX2 + FMA), OPENBLAS_L2_SIZE unset for it;
// BM_CorrelationOpenBLAS runs there, labelled with the core that ran. When the environment set
// another core, BM_CorrelationOpenBLASEnvCore times that one too (each row in a child process
// started with the environment's OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE), labelled likewise.
// Each core's correlation matrices are first checked against SimdCovariance's (141 x 600,
// double: 1e-12 relative to the largest entry); a core that computes wrong results is
// excluded, its rows skipped with the error, and main() says so.
//
// Memory: the rows time the kernels, not the page faults of their first touches. A row whose
// call outlasts the benchmark's minimum time runs one iteration a repetition, and that
// iteration was a first call: the kernel's workspace (our tile store, OpenBLAS's centred copy)
// still to be faulted in. And every call returns three new m x m matrices (100 MB at 2048
// markers), which glibc maps anew and the kernel zeroes page by page: SimdCovariance advises
// them into huge pages, the generic path that wraps OpenBLAS and Eigen does not. So run()
// makes one untimed call first, and main() sets the allocator as the tool does
// (tune_allocator, support/allocator.hpp: large blocks reused from the heap). Measured
// 2026-12-25, one thread, double, medians of 3: at 2048 x 6000 ours took 827-851 ms before,
// 756-761 ms with the untimed call and 730 ms with both; OpenBLAS (SkylakeX) 1333 ms, 1146-1149
// and 920-926 ms. At 141 x 6000 neither changed (4.1-4.2 and 7.9-8.0 ms).
#include <benchmark/benchmark.h>

#include <optimark/correlation.hpp>
#include <optimark/covariance.hpp>
#include <optimark/layout.hpp>
#include <optimark/sample.hpp>
#include <optimark/support/allocator.hpp>
#include <optimark/fast/simd_covariance.hpp>
#include <optimark/synth/dense.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <immintrin.h>
#include <sys/wait.h>
#include <time.h>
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

// ---- the FMA peak of one core ----------------------------------------------------------------

/// Seconds for `reps` rounds of 16 independent FMA chains (2 flops per lane each): long enough
/// chains that the FMA latency is hidden, short enough that everything stays in registers.
/// This thread's CPU time (s): what Google Benchmark's rates are measured in, so that the peak
/// and the rows it divides are timed alike (and a busy machine's other work counts in neither).
double thread_seconds() {
  timespec t;
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

__attribute__((target("avx512f"))) double fma_seconds_avx512(bool single, long reps) {
  const double t0 = thread_seconds();
  if (single) {
    __m512 a[16], b = _mm512_set1_ps(0.999999f), c = _mm512_set1_ps(1e-7f);
    for (int i = 0; i < 16; ++i) a[i] = _mm512_set1_ps(1.0f + 0.001f * float(i));
    for (long r = 0; r < reps; ++r)
      for (int i = 0; i < 16; ++i) a[i] = _mm512_fmadd_ps(a[i], b, c);
    __m512 sum = a[0];
    for (int i = 1; i < 16; ++i) sum = _mm512_add_ps(sum, a[i]);
    volatile float sink = _mm512_reduce_add_ps(sum);
    (void)sink;
  } else {
    __m512d a[16], b = _mm512_set1_pd(0.9999999), c = _mm512_set1_pd(1e-9);
    for (int i = 0; i < 16; ++i) a[i] = _mm512_set1_pd(1.0 + 0.001 * double(i));
    for (long r = 0; r < reps; ++r)
      for (int i = 0; i < 16; ++i) a[i] = _mm512_fmadd_pd(a[i], b, c);
    __m512d sum = a[0];
    for (int i = 1; i < 16; ++i) sum = _mm512_add_pd(sum, a[i]);
    volatile double sink = _mm512_reduce_add_pd(sum);
    (void)sink;
  }
  return thread_seconds() - t0;
}
__attribute__((target("avx2,fma"))) double fma_seconds_avx2(bool single, long reps) {
  const double t0 = thread_seconds();
  if (single) {
    __m256 a[16], b = _mm256_set1_ps(0.999999f), c = _mm256_set1_ps(1e-7f);
    for (int i = 0; i < 16; ++i) a[i] = _mm256_set1_ps(1.0f + 0.001f * float(i));
    for (long r = 0; r < reps; ++r)
      for (int i = 0; i < 16; ++i) a[i] = _mm256_fmadd_ps(a[i], b, c);
    alignas(32) float out[8];
    __m256 sum = a[0];
    for (int i = 1; i < 16; ++i) sum = _mm256_add_ps(sum, a[i]);
    _mm256_store_ps(out, sum);
    volatile float sink = out[0];
    (void)sink;
  } else {
    __m256d a[16], b = _mm256_set1_pd(0.9999999), c = _mm256_set1_pd(1e-9);
    for (int i = 0; i < 16; ++i) a[i] = _mm256_set1_pd(1.0 + 0.001 * double(i));
    for (long r = 0; r < reps; ++r)
      for (int i = 0; i < 16; ++i) a[i] = _mm256_fmadd_pd(a[i], b, c);
    alignas(32) double out[4];
    __m256d sum = a[0];
    for (int i = 1; i < 16; ++i) sum = _mm256_add_pd(sum, a[i]);
    _mm256_store_pd(out, sum);
    volatile double sink = out[0];
    (void)sink;
  }
  return thread_seconds() - t0;
}

/// One core's FMA rate in flop/s (the best of `runs` runs of `reps` rounds: 5 x 4M before the
/// benchmarks, 3 x 1M beside each row; a round is 16 FMAs, so 4M rounds of double AVX-512 are
/// 1.02 GFLOP, about 12 ms at the 87 GFLOP/s measured here), with the widest vectors this CPU
/// has; 0 without AVX2 + FMA.
double fma_peak(bool single, int runs = 5, long reps = 4000000) {
  const bool avx512 = __builtin_cpu_supports("avx512f");
  if (!avx512 && !(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))) return 0;
  const int lanes = (avx512 ? 64 : 32) / (single ? 4 : 8);
  double best = 1e300;
  for (int k = 0; k < runs; ++k)
    best = std::min(best, avx512 ? fma_seconds_avx512(single, reps) : fma_seconds_avx2(single, reps));
  return double(reps) * 16.0 * lanes * 2.0 / best;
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

/// GFLOPs (6 M^2 N per call: three axes, full products) and peak_fraction: the triangle's flops
/// (3 M (M + 1) N, what a symmetric product must do) over one core's FMA peak times `threads`,
/// the peak measured here, just after the row's timing (fma_peak_gflops: one core's).
template <typename Scalar>
void rate_counters(benchmark::State& state, optimark::Index m, optimark::Index n, int threads) {
  state.counters["GFLOPs"] = benchmark::Counter(6.0 * double(m) * double(m) * double(n) * 1e-9,
                                                benchmark::Counter::kIsIterationInvariantRate);
  const double core_peak = fma_peak(std::is_same<Scalar, float>::value, 3, 1000000);
  state.counters["fma_peak_gflops"] = core_peak * 1e-9;
  const double peak = core_peak * double(threads);
  if (peak > 0)
    state.counters["peak_fraction"] = benchmark::Counter(3.0 * double(m) * double(m + 1) * double(n) / peak,
                                                         benchmark::Counter::kIsIterationInvariantRate);
}

/// Threads a kernel runs on (SimdCovariance's team; 1 for the others).
template <typename Kernel>
int threads_of(const Kernel& k) {
  if constexpr (std::is_same<Kernel, optimark::SimdCovariance>::value) return k.threads();
  else return 1;
}

template <typename Scalar, typename Kernel>
void run(benchmark::State& state, Kernel kernel = Kernel()) {
  const optimark::Index m = state.range(0), n = state.range(1);
  const auto sample = make_sample<Scalar>(m, n);
  // One untimed call first, for every kernel (see "Memory" at the top).
  benchmark::DoNotOptimize(optimark::pearson_per_axis(sample, kernel)[0].data());
  for (auto _ : state) {
    auto r = optimark::pearson_per_axis(sample, kernel);
    benchmark::DoNotOptimize(r[0].data());
    benchmark::DoNotOptimize(r[2].data());
    benchmark::ClobberMemory();
  }
  rate_counters<Scalar>(state, m, n, threads_of(kernel));
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(3 * m * n) * int64_t(sizeof(Scalar)));
  state.SetItemsProcessed(int64_t(state.iterations()));
}

/// The textbook loop (../shared/docs/perf-notes.md's "naive scalar loop": both triangles, no symmetry).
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
std::string g_openblas_core;  // the core this process's OpenBLAS runs
std::string g_openblas_wrong;  // why it is excluded, or empty

template <typename Scalar>
void BM_CorrelationOpenBLAS(benchmark::State& state) {
  if (!g_openblas_wrong.empty()) {
    state.SkipWithError(g_openblas_wrong.c_str());
    return;
  }
  state.SetLabel("core " + g_openblas_core);
  run<Scalar, OpenBlasCovariance>(state);
}

/// max |C - C_ref| / max |C_ref| over the three per-axis correlation matrices of OpenBLAS and
/// of SimdCovariance, 141 markers x 600 frames, double.
double openblas_relative_error() {
  const auto sample = make_sample<double>(141, 600);
  OpenBlasCovariance blas;
  optimark::SimdCovariance simd;
  const auto a = optimark::pearson_per_axis(sample, blas), b = optimark::pearson_per_axis(sample, simd);
  double diff = 0, scale = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    diff = std::max(diff, (a[k] - b[k]).cwiseAbs().maxCoeff());
    scale = std::max(scale, b[k].cwiseAbs().maxCoeff());
  }
  return diff / scale;
}

/// The child of BM_CorrelationOpenBLASEnvCore: `--openblas-child float|double M N` times the
/// OpenBLAS correlation under the core this process loaded and prints
/// "core NAME relerr X seconds S" (S per call, the mean CPU time over at least 0.5 s and 3 calls, after one untimed call).
int openblas_child(const std::string& scalar, optimark::Index m, optimark::Index n) {
  openblas_set_num_threads(1);
  const double err = openblas_relative_error();
  const auto time = [&](auto tag) {
    using Scalar = decltype(tag);
    const auto sample = make_sample<Scalar>(m, n);
    OpenBlasCovariance blas;
    benchmark::DoNotOptimize(optimark::pearson_per_axis(sample, blas)[0].data());  // untimed, as in run()
    long calls = 0;
    const double t0 = thread_seconds();  // CPU time, as the rows of the parent
    double seconds = 0;
    while (calls < 3 || seconds < 0.5) {
      auto r = optimark::pearson_per_axis(sample, blas);
      benchmark::DoNotOptimize(r[0].data());
      ++calls;
      seconds = thread_seconds() - t0;
    }
    return seconds / double(calls);
  };
  const double s = scalar == "float" ? time(float{}) : time(double{});
  std::printf("core %s relerr %.3g seconds %.9g\n", openblas_get_corename(), err, s);
  return 0;
}

/// The environment's OpenBLAS core (OPTIMARK_BENCH_ENV_CORE, saved by main() before it switched
/// to the best one), timed in a child process per row: manual time, one iteration.
template <typename Scalar>
void BM_CorrelationOpenBLASEnvCore(benchmark::State& state, int64_t m, int64_t n) {
  const char* core = std::getenv("OPTIMARK_BENCH_ENV_CORE");
  const char* l2 = std::getenv("OPTIMARK_BENCH_ENV_L2");
  const std::string cmd = std::string("env -u OPTIMARK_BENCH_ROLE OPENBLAS_CORETYPE='") + (core ? core : "") + "'" +
                          (l2 && *l2 ? std::string(" OPENBLAS_L2_SIZE='") + l2 + "'" : std::string(" -u OPENBLAS_L2_SIZE")) +
                          " OPTIMARK_BENCH_ROLE=child /proc/" + std::to_string(::getpid()) + "/exe --openblas-child " +
                          (std::is_same<Scalar, float>::value ? "float " : "double ") + std::to_string(m) + " " +
                          std::to_string(n);
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    ::pclose(p);
  }
  char name[64] = {0};
  double err = 0, seconds = 0;
  if (std::sscanf(out.c_str(), "core %63s relerr %lf seconds %lf", name, &err, &seconds) != 3) {
    state.SkipWithError(("the child process gave no timing: " + out).c_str());
    return;
  }
  if (!(err <= 1e-12)) {
    state.SkipWithError(("excluded: OpenBLAS core " + std::string(name) + " computes wrong results (relative error " +
                         std::to_string(err) + ")").c_str());
    return;
  }
  for (auto _ : state) state.SetIterationTime(seconds);
  state.SetLabel(std::string("core ") + name + " (the environment's)");
  rate_counters<Scalar>(state, m, n, 1);
}

/// The best OpenBLAS core type this CPU runs.
const char* best_openblas_core() {
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512vl"))
    return "SkylakeX";
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return "Haswell";
  return nullptr;
}
#endif
template <typename Scalar>
void BM_CorrelationOptimized(benchmark::State& state) {
  run<Scalar, optimark::SimdCovariance>(state);
}

/// The optimised kernel with each block packed before its products, not inside the previous
/// block's micro-kernels (SimdCovariance::set_overlap_packing(false)): the baseline of that
/// overlap, which applies to AVX-512 double up to 192 markers (Engine::overlaps_packing).
template <typename Scalar>
void BM_CorrelationOptimizedPackBetween(benchmark::State& state) {
  optimark::SimdCovariance kernel;
  kernel.set_overlap_packing(false);
  run<Scalar>(state, kernel);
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
BENCHMARK_TEMPLATE(BM_CorrelationOptimizedPackBetween, double)
    ->ArgNames({"markers", "frames"})
    ->ArgsProduct({{25, 56, 141}, {600, 6000}})
    ->Unit(benchmark::kMillisecond);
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
  optimark::tune_allocator();  // before any thread; see "Memory" at the top
#ifdef OPTIMARK_HAVE_OPENBLAS
  if (argc == 5 && std::string(argv[1]) == "--openblas-child")
    return openblas_child(argv[2], std::atol(argv[3]), std::atol(argv[4]));
  // OpenBLAS reads OPENBLAS_CORETYPE when it is loaded (before main): switch to the best core
  // this CPU runs and re-exec once, keeping the environment's choice to time it as well.
  const char* best = best_openblas_core();
  const char* env_core = std::getenv("OPENBLAS_CORETYPE");
  if (std::getenv("OPTIMARK_BENCH_ROLE") == nullptr && best && (env_core == nullptr || std::strcmp(env_core, best) != 0)) {
    if (env_core) {
      ::setenv("OPTIMARK_BENCH_ENV_CORE", env_core, 1);
      const char* l2 = std::getenv("OPENBLAS_L2_SIZE");
      ::setenv("OPTIMARK_BENCH_ENV_L2", l2 ? l2 : "", 1);
    }
    ::setenv("OPENBLAS_CORETYPE", best, 1);
    ::unsetenv("OPENBLAS_L2_SIZE");
    ::setenv("OPTIMARK_BENCH_ROLE", "main", 1);
    ::execv("/proc/self/exe", argv);  // returns only on failure: carry on with the core loaded
  }
  openblas_set_num_threads(1);
  g_openblas_core = openblas_get_corename();
  const double err = openblas_relative_error();
  if (!(err <= 1e-12))
    g_openblas_wrong = "excluded: OpenBLAS core " + g_openblas_core + " computes wrong results (relative error " +
                       std::to_string(err) + " against SimdCovariance)";
  std::fprintf(stderr, "OpenBLAS kernel: %s (OPENBLAS_CORETYPE=%s), the best this CPU runs: %s; relative error %.2g%s\n",
               g_openblas_core.c_str(), std::getenv("OPENBLAS_CORETYPE") ? std::getenv("OPENBLAS_CORETYPE") : "unset",
               best ? best : "none known", err, g_openblas_wrong.empty() ? "" : " - EXCLUDED");
  benchmark::AddCustomContext("openblas_core", g_openblas_core);
  if (const char* e = std::getenv("OPTIMARK_BENCH_ENV_CORE")) {
    std::fprintf(stderr, "the environment's OpenBLAS core %s is timed too (BM_CorrelationOpenBLASEnvCore)\n", e);
    benchmark::AddCustomContext("openblas_env_core", e);
    for (const char* scalar : {"double", "float"})
      for (int64_t m : {25, 56, 141, 512, 2048})
        for (int64_t n : {600, 6000}) {
          const std::string name = std::string("BM_CorrelationOpenBLASEnvCore<") + scalar + ">/markers:" +
                                   std::to_string(m) + "/frames:" + std::to_string(n);
          auto* b = std::string(scalar) == "double"
                        ? benchmark::RegisterBenchmark(name.c_str(), BM_CorrelationOpenBLASEnvCore<double>, m, n)
                        : benchmark::RegisterBenchmark(name.c_str(), BM_CorrelationOpenBLASEnvCore<float>, m, n);
          b->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
        }
  }
#endif
  const double peak_double = fma_peak(false), peak_float = fma_peak(true);  // flop/s, one core
  std::fprintf(stderr, "FMA peak of one core: %.1f GFLOP/s double, %.1f float (%s)\n", peak_double * 1e-9,
               peak_float * 1e-9, __builtin_cpu_supports("avx512f") ? "AVX-512" : "AVX2");
  benchmark::AddCustomContext("fma_peak_gflops_double", std::to_string(peak_double * 1e-9));
  benchmark::AddCustomContext("fma_peak_gflops_float", std::to_string(peak_float * 1e-9));
  benchmark::AddCustomContext("simd_isa", optimark::simd::isa_name(optimark::SimdCovariance().isa()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
