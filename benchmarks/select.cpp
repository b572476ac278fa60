// Layout selection time: the conditional-variance optimiser (select/optimizer.hpp, "variance"),
// the recommendation (select/model_selection.hpp, "optimized": inner cross-validation over its
// candidates) and the greedy held-out selector (select/greedy.hpp), in one binary so that one run
// compares them; and BM_EvaluateNested, what `optimark evaluate --nested` spends choosing and
// scoring every method (compare/comparison.hpp) at the counts. Input: synthesize_dense(M, N) prepared for evaluation at stride 1, one
// region, 5 blocks (outside the timing). Timed: building the selector (covariance, resp. the
// per-block Gram matrices) and one select(K), i.e. what `evaluate` spends per method and fold.
//
//   ./bench_select
//   ./bench_select --benchmark_filter='markers:141/'
//
// BM_CvCriterion{Reference,Fast}: one evaluation of greedy's criterion on a layout of K markers,
// linear_cv_sse (gram_cv.hpp, O(p^2 q) per fold) against GramCvCriterion::sse (greedy.hpp,
// O(p^3) per fold after its set-up, which is not timed: the criterion and the rows of C C and
// C T it caches for the layout's coordinates on the first call). Greedy itself scores a step's
// candidates in one call, sse_extended.
//
// Shapes: the built-in capture's size (141 markers; 600 frames) and a 468-point face tracker's
// (468 markers, 232 frames); and dense meshes (5,023 x 200, 35,709 x 67: frame space, with
// BM_SelectQr), whose peak memory bench_select_rss measures.
#include <optimark/support/svd_instance.hpp>  // first: the SVD is compiled in instances/
#include <benchmark/benchmark.h>

#include <optimark/compare/comparison.hpp>
#include <optimark/eval/fold_error.hpp>
#include <optimark/eval/gram_cv.hpp>
#include <optimark/select/frame_cv.hpp>
#include <optimark/select/greedy.hpp>
#include <optimark/select/optimizer.hpp>
#include <optimark/eval/protocol.hpp>
#include <optimark/select/registry.hpp>
#include <optimark/regions.hpp>
#include <optimark/synth/dense.hpp>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

namespace {

optimark::EvaluationData prepared(int64_t markers, int64_t frames) {
  const optimark::Capture c = optimark::synthesize_dense(markers, frames, 7);
  optimark::EvaluationProtocol p;
  p.stride = 1;
  return optimark::prepare_evaluation(c, optimark::RegionMap::single(c), p);
}

void BM_SelectVariance(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  for (auto _ : state) {
    const optimark::ConditionalVarianceSelector s(d);
    benchmark::DoNotOptimize(s.select(state.range(2)).markers.data());
  }
}

void BM_SelectOptimized(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  const auto method = optimark::make_method("optimized");
  for (auto _ : state) benchmark::DoNotOptimize(method->choose(d, state.range(2), {}).selected.data());
}

/// Every method of the registry but `skip` (greedy where it takes minutes), nested, at `counts`
/// on synthesize_dense(M, N) prepared at stride 1 (the preparation untimed).
void evaluate_nested(benchmark::State& state, const std::vector<optimark::Index>& counts, bool with_greedy) {
  const optimark::Capture c = optimark::synthesize_dense(state.range(0), state.range(1), 7);
  optimark::EvaluationProtocol p;
  p.stride = 1;
  const optimark::EvaluationData d = optimark::prepare_evaluation(c, optimark::RegionMap::single(c), p);
  optimark::MethodSettings settings;
  settings.capture = &c;
  settings.regions = optimark::RegionMap::single(c);
  for (auto _ : state) {
    const optimark::MethodComparison cmp(d, true);
    std::size_t rows = 0;
    for (const auto& name : optimark::method_names()) {
      if (name == "greedy" && !with_greedy) continue;
      if (name == "random") {
        std::vector<std::unique_ptr<optimark::LayoutMethod>> draws;
        for (int i = 0; i < 20; ++i) draws.push_back(std::make_unique<optimark::RandomMethod>(1 + i));
        rows += cmp.run_draws(draws, counts).size();
      } else {
        rows += cmp.run(*optimark::make_method(name, settings), counts).size();
      }
    }
    benchmark::DoNotOptimize(rows);
  }
}

void BM_EvaluateNested(benchmark::State& state) { evaluate_nested(state, {6, 10, 15, 20}, true); }
void BM_EvaluateNestedLarge(benchmark::State& state) { evaluate_nested(state, {10, 20, 40}, state.range(2) != 0); }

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
  benchmark::DoNotOptimize(c.sse(sel));  // caches the layout's rows: set-up, not timed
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
/// The selectors' shapes: the smoke size, the built-in capture's, the face tracker's at K = 10, 20, 40.
void selection_shapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"markers", "frames", "K"});
  for (const auto& args : std::vector<std::vector<int64_t>>{
           {41, 200, 6}, {141, 600, 6}, {141, 600, 20}, {468, 232, 10}, {468, 232, 20}, {468, 232, 40}})
    b->Args(args);
  b->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_SelectVariance)->Apply(selection_shapes);
BENCHMARK(BM_SelectOptimized)->Apply(selection_shapes);
BENCHMARK(BM_SelectGreedy)->Apply(selection_shapes);

/// Dense meshes, in frame space (eval/protocol.hpp): FLAME's 5,023 vertices x 200 frames and a
/// 35,709-vertex face reconstruction x 67 frames, K = 40; one iteration each (seconds).
void dense_shapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"markers", "frames", "K"});
  for (const auto& args : std::vector<std::vector<int64_t>>{{5023, 200, 40}, {35709, 67, 40}}) b->Args(args);
  b->Unit(benchmark::kSecond)->Iterations(1);
}
void BM_SelectQr(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  const auto method = optimark::make_method("qr");
  for (auto _ : state) benchmark::DoNotOptimize(method->choose(d, state.range(2), {}).selected.data());
}
BENCHMARK(BM_SelectVariance)->Apply(dense_shapes);
BENCHMARK(BM_SelectQr)->Apply(dense_shapes);
BENCHMARK(BM_SelectOptimized)->Apply(dense_shapes);
BENCHMARK(BM_SelectGreedy)->Apply(dense_shapes);

/// The right singular vectors of a dense mesh's displacements [N, 3M] (QR's set-up, once per
/// training set): Eigen's BDCSVD on the wide matrix (the dense form's, the reference) against
/// wide_right_singular_vectors (select/baselines.hpp: a Householder QR of the transpose, then
/// the N x N SVD), which the frame-space form uses.
void BM_WideSvdReference(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        Eigen::BDCSVD<Eigen::MatrixXd>(d.displacement, Eigen::ComputeThinV).matrixV().data());
}
void BM_WideSvdQr(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(optimark::wide_right_singular_vectors(d.displacement).data());
}
BENCHMARK(BM_WideSvdReference)->ArgNames({"markers", "frames"})->Args({41, 30})->Args({35709, 67})->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_WideSvdQr)->ArgNames({"markers", "frames"})->Args({41, 30})->Args({35709, 67})->Unit(benchmark::kMillisecond)->Iterations(1);

/// One greedy step in frame space: every one-marker extension of a K-marker layout scored, by
/// the naive reference (FoldErrors::cv_sse of each extension: a fit per candidate and block)
/// and by FrameCvCriterion::sse_extended (select/frame_cv.hpp, the kernel form).
std::vector<std::vector<optimark::Index>> extensions(const optimark::EvaluationData& d, const std::vector<optimark::Index>& sel) {
  std::vector<std::vector<optimark::Index>> units;
  for (optimark::Index j = 0; j < d.marker_count(); ++j)
    if (std::find(sel.begin(), sel.end(), j) == sel.end()) units.push_back({j});
  return units;
}
void BM_FrameCvStepReference(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  const optimark::FoldErrors errors(d);
  const auto sel = first_markers(state.range(2));
  const auto units = extensions(d, sel);
  for (auto _ : state)
    for (const auto& u : units) {
      std::vector<optimark::Index> ext = sel;
      ext.push_back(u[0]);
      benchmark::DoNotOptimize(errors.cv_sse(ext));
    }
}
void BM_FrameCvStepFast(benchmark::State& state) {
  const optimark::EvaluationData d = prepared(state.range(0), state.range(1));
  const optimark::FrameCvCriterion c(d);
  const auto sel = first_markers(state.range(2));
  const auto units = extensions(d, sel);
  for (auto _ : state) benchmark::DoNotOptimize(c.sse_extended(sel, units).data());
}
BENCHMARK(BM_FrameCvStepReference)->ArgNames({"markers", "frames", "K"})->Args({3000, 67, 10})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrameCvStepFast)->ArgNames({"markers", "frames", "K"})->Args({3000, 67, 10})->Unit(benchmark::kMillisecond);

// All methods, nested, at K = 6, 10, 15, 20 (the built-in capture's shape) ...
BENCHMARK(BM_EvaluateNested)
    ->ArgNames({"markers", "frames"})
    ->Args({41, 200})  // smoke size
    ->Args({141, 600})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
// ... and at K = 10, 20, 40 on the face tracker's shape, without greedy (greedy:0) and with it.
BENCHMARK(BM_EvaluateNestedLarge)
    ->ArgNames({"markers", "frames", "greedy"})
    ->Args({468, 232, 0})
    ->Args({468, 232, 1})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

BENCHMARK_MAIN();
