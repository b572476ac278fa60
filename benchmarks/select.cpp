// Layout selection time: the conditional-variance optimiser (eval/optimizer.hpp) against the
// greedy held-out selector (eval/greedy.hpp) it is the alternative to, in one binary so that
// one run compares them. Input: synthesize_dense(M, N) prepared for evaluation at stride 1, one
// region, 5 blocks (outside the timing). Timed: building the selector (covariance, resp. the
// per-block Gram matrices) and one select(K), i.e. what `evaluate` spends per method and fold.
//
//   ./bench_select
//   ./bench_select --benchmark_filter='markers:141/'
//
// BM_CvCriterion{Reference,Fast}: one evaluation of greedy's criterion on a layout of K markers,
// linear_cv_sse (gram_cv.hpp, O(p^2 q) per fold) against GramCvCriterion::sse (greedy.hpp,
// O(p^3) per fold after its set-up, which is not timed); greedy calls it once per candidate.
//
// Shapes: the built-in capture's size (141 markers; 600 frames) and a 468-point face tracker's
// (468 markers, 232 frames; greedy only at K = 10 there: it takes minutes beyond).
#include <benchmark/benchmark.h>

#include <optimark/eval/gram_cv.hpp>
#include <optimark/eval/greedy.hpp>
#include <optimark/eval/optimizer.hpp>
#include <optimark/eval/protocol.hpp>
#include <optimark/regions.hpp>
#include <optimark/synth/dense.hpp>

#include <cstdint>
#include <vector>

namespace {

optimark::EvaluationData prepared(int64_t markers, int64_t frames) {
  const optimark::Capture c = optimark::synthesize_dense(markers, frames, 7);
  optimark::EvaluationProtocol p;
  p.stride = 1;
  return optimark::prepare_evaluation(c, optimark::RegionMap::single(c), p);
}

void BM_SelectOptimized(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  for (auto _ : state) {
    const optimark::ConditionalVarianceSelector s(d);
    benchmark::DoNotOptimize(s.select(state.range(2)).markers.data());
  }
}

void BM_SelectGreedy(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  for (auto _ : state) {
    optimark::GreedySelector s(d);
    benchmark::DoNotOptimize(s.select(state.range(2)).markers.data());
  }
}

std::vector<optimark::Index> first_markers(int64_t k) {
  std::vector<optimark::Index> sel;
  for (int64_t j = 0; j < k; ++j) sel.push_back(optimark::Index(3 * j));  // spread over the markers
  return sel;
}

void BM_CvCriterionReference(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  const optimark::FoldGrams g = optimark::fold_grams(d);
  const auto sel = first_markers(state.range(2));
  for (auto _ : state) benchmark::DoNotOptimize(optimark::linear_cv_sse(g, sel));
}

void BM_CvCriterionFast(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  const optimark::GramCvCriterion c(optimark::fold_grams(d));
  const auto sel = first_markers(state.range(2));
  for (auto _ : state) benchmark::DoNotOptimize(c.sse(sel));
}

}  // namespace

BENCHMARK(BM_CvCriterionReference)
    ->ArgNames({"markers", "frames", "K"})
    ->Args({41, 200, 6})
    ->Args({141, 600, 6})
    ->Args({141, 600, 20})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CvCriterionFast)
    ->ArgNames({"markers", "frames", "K"})
    ->Args({41, 200, 6})
    ->Args({141, 600, 6})
    ->Args({141, 600, 20})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SelectOptimized)
    ->ArgNames({"markers", "frames", "K"})
    ->Args({41, 200, 6})  // smoke size
    ->Args({141, 600, 6})
    ->Args({141, 600, 20})
    ->Args({468, 232, 10})
    ->Args({468, 232, 20})
    ->Args({468, 232, 40})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SelectGreedy)
    ->ArgNames({"markers", "frames", "K"})
    ->Args({41, 200, 6})
    ->Args({141, 600, 6})
    ->Args({141, 600, 20})
    ->Args({468, 232, 10})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
