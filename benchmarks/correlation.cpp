// Correlation throughput: the naive definition against the optimised kernel, one binary so
// that one run compares them. Each call computes a region's three per-axis correlation
// matrices (centre, product, normalise) from [N, M] position matrices.
//
//   ./bench_correlation --benchmark_filter='markers:141/frames:6000'
//
// Counters: GFLOPs = 6 * M^2 * N per call (three axes, full M x M products, two flops per
// multiply-add) as a rate; bytes = the input read once per call.
#include <benchmark/benchmark.h>

#include <optimark/correlation.hpp>
#include <optimark/covariance.hpp>
#include <optimark/sample.hpp>

#include <cstdint>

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

template <typename Scalar, typename Kernel>
void run(benchmark::State& state) {
  const optimark::Index m = state.range(0), n = state.range(1);
  const auto sample = make_sample<Scalar>(m, n);
  Kernel kernel;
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

template <typename Scalar>
void BM_CorrelationNaive(benchmark::State& state) {
  run<Scalar, optimark::NaiveCovariance>(state);
}
template <typename Scalar>
void BM_CorrelationOptimized(benchmark::State& state) {
  run<Scalar, optimark::RankUpdateCovariance>(state);
}

void shapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"markers", "frames"});
  for (int64_t m : {25, 141, 512, 2048})
    for (int64_t n : {600, 6000}) b->Args({m, n});
  b->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK_TEMPLATE(BM_CorrelationNaive, double)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationNaive, float)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationOptimized, double)->Apply(shapes);
BENCHMARK_TEMPLATE(BM_CorrelationOptimized, float)->Apply(shapes);

BENCHMARK_MAIN();
