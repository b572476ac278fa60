// select/method.hpp, methods.hpp, model_selection.hpp, registry.hpp, comparison.hpp: the seam
// exercised by a method written here (outside the library), the nested numbers frame by frame,
// the inner cross-validated choice by its definition, the draws' means field by field, the
// constraints honoured or refused, the error-target search, the seed method through the seam.
#include <doctest/doctest.h>

#include <optimark/compare/comparison.hpp>
#include <optimark/compare/evaluation.hpp>
#include <optimark/select/registry.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

#include "eval/eval_support.hpp"

namespace {

/// A user's method: the K markers whose displacements vary most on the training frames (sum
/// of the 3 coordinates' variances; ties: the lower index). Counts its calls.
class MostMoving : public LayoutMethod {
 public:
  explicit MostMoving(std::shared_ptr<int> calls = std::make_shared<int>(0)) : calls_(std::move(calls)) {}
  std::string name() const override { return "most-moving"; }
  ClusteredLayout choose(const EvaluationData& t, Index k, const SelectionConstraints&) const override {
    ++*calls_;
    return with_clusters(t, pick(t, k));
  }
  static std::vector<Index> pick(const EvaluationData& t, Index k) {
    std::vector<std::pair<double, Index>> v;
    for (Index j = 0; j < t.marker_count(); ++j) {
      const Eigen::MatrixXd x = t.displacement.middleCols(3 * j, 3);
      v.emplace_back(-(x.rowwise() - x.colwise().mean()).squaredNorm(), j);
    }
    std::sort(v.begin(), v.end());
    std::vector<Index> out;
    for (Index i = 0; i < k; ++i) out.push_back(v[std::size_t(i)].second);
    return out;
  }

 private:
  std::shared_ptr<int> calls_;
};

/// Another: the first K markers.
class FirstK : public LayoutMethod {
 public:
  std::string name() const override { return "first"; }
  bool looks_at_motion() const override { return false; }
  ClusteredLayout choose(const EvaluationData& t, Index k, const SelectionConstraints&) const override {
    std::vector<Index> s;
    for (Index j = 0; j < k; ++j) s.push_back(j);
    return with_clusters(t, s);
  }
};

/// Markers 0 and 4 (one in each region of the two-region test), or marker 0 alone at K = 1.
class Alternate : public LayoutMethod {
 public:
  std::string name() const override { return "alternate"; }
  ClusteredLayout choose(const EvaluationData& t, Index k, const SelectionConstraints&) const override {
    return with_clusters(t, k == 1 ? std::vector<Index>{0} : std::vector<Index>{0, 4});
  }
};

/// A method that breaks the contract.
class Twice : public LayoutMethod {
 public:
  std::string name() const override { return "twice"; }
  ClusteredLayout choose(const EvaluationData& t, Index, const SelectionConstraints&) const override {
    ClusteredLayout l = with_clusters(t, {0, 1});
    l.selected[1] = 0;
    return l;
  }
};

double detail_of(const ClusteredLayout& l, const std::string& key) {
  for (const auto& [k, v] : l.details)
    if (k == key) return v;
  FAIL("no detail " << key);
  return 0;
}

EvaluationData test_data(const Capture& c) { return prepare_evaluation(c, RegionMap::single(c), {2, 5, 1e-3}); }

}  // namespace

TEST_SUITE("compare") {
  TEST_CASE("the seam: a method written outside the library - plain and nested - by the definition frame by frame") {
    const Capture c = combination_capture(300, 6, 7, 0.3);
    const EvaluationData d = test_data(c);
    auto calls = std::make_shared<int>(0);
    const MostMoving method(calls);
    const MethodComparison cmp(d, true);
    const std::vector<MethodRow> rows = cmp.run(method, {2, 3});
    REQUIRE(rows.size() == 2);
    CHECK(*calls == 2 * 6);  // every K on all frames and on each of the 5 folds' training frames
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Index k = Index(i) + 2;
      CAPTURE(k);
      const MethodRow& r = rows[i];
      CHECK(r.method == "most-moving");
      CHECK(r.requested == k);
      CHECK(r.layout.selected == MostMoving::pick(d, k));
      CHECK(r.layout.owner == assign_by_correlation(d, r.layout.selected));
      CHECK(r.linear.overall.rmse_mm == evaluate_linear(d, r.layout.selected).overall.rmse_mm);
      // Nested: fold b's layout chosen on training_data(d, b), the map fitted without block b,
      // every test frame's error by the definition.
      double sse = 0;
      REQUIRE(r.nested_layouts.size() == 5);
      for (Index b = 0; b < 5; ++b) {
        const std::vector<Index> sel = MostMoving::pick(training_data(d, b), k);
        CHECK(r.nested_layouts[std::size_t(b)] == sel);
        sse += definition_block_sse(d, sel, b, {b});
      }
      CHECK(r.nested_rmse == doctest::Approx(std::sqrt(sse / double(d.frame_count() * d.marker_count()))).epsilon(1e-8));
      CHECK(r.nested_rmse_influence > 0);
    }
    // Without nesting, no nested numbers; the contract is checked.
    const MethodComparison plain(d, false);
    CHECK(plain.run(method, {2}).front().nested_rmse == -1);
    CHECK_THROWS_WITH_AS(plain.run(Twice(), {2}), doctest::Contains("[optimark.select.contract]"), invalid_input);
  }

  TEST_CASE("optimized: the candidate of least inner cross-validated error - by its definition") {
    const Capture c = combination_capture(300, 6, 11, 0.5);
    const EvaluationData d = test_data(c);
    const std::vector<std::shared_ptr<const LayoutMethod>> candidates = {
        std::make_shared<FirstK>(), std::make_shared<MostMoving>(), std::make_shared<QrMethod>()};
    const InnerCvSelection selection(candidates, "chooser");
    for (Index k : {Index(1), Index(2), Index(4)}) {
      CAPTURE(k);
      const ClusteredLayout l = selection.choose(d, k, {});
      // By hand: each candidate's layouts chosen without block b, tested on b frame by frame
      // (d has 5 blocks, so the 5 inner blocks are d's own).
      std::size_t best = 0;
      std::vector<double> rmse;
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        double sse = 0;
        for (Index b = 0; b < 5; ++b)
          sse += definition_block_sse(d, candidates[i]->choose(training_data(d, b), k, {}).selected, b, {b});
        rmse.push_back(std::sqrt(sse / double(d.frame_count() * d.marker_count())));
        CHECK(detail_of(l, "inner_rmse_mm_" + candidates[i]->name()) == doctest::Approx(rmse.back()).epsilon(1e-8));
        if (rmse.back() < rmse[best]) best = i;
      }
      CHECK(detail_of(l, "chosen_candidate") == double(best));
      CHECK(l.selected == candidates[best]->choose(d, k, {}).selected);
      CHECK(l.note.find("chose " + candidates[best]->name()) != std::string::npos);
    }
    // choose_all(K...) gives what choose(K) gives one K at a time.
    const auto all = selection.prepare(d, {})->choose_all({4, 1});
    CHECK(all[0].selected == selection.choose(d, 4, {}).selected);
    CHECK(all[1].selected == selection.choose(d, 1, {}).selected);
    // Inside an outer nested evaluation: training data of 4 blocks, inner folds of 3.
    const MethodComparison cmp(d, true);
    CHECK(cmp.run(selection, {2}).front().nested_rmse > 0);
    // Too few frames to cut into inner blocks of 2; too few inner blocks; no candidate.
    const Capture short_c = combination_capture(9, 6, 11, 0.5);
    const EvaluationData few = prepare_evaluation(short_c, RegionMap::single(short_c), {1, 2, 1e-3});
    CHECK_THROWS_WITH_AS(selection.choose(few, 2, {}), doctest::Contains("[optimark.select.inner_folds]"), invalid_input);
    CHECK_THROWS_WITH_AS(InnerCvSelection(candidates, "x", 2), doctest::Contains("[optimark.select.inner_folds]"),
                         invalid_input);
    CHECK_THROWS_WITH_AS(InnerCvSelection({}), doctest::Contains("[optimark.select.candidates]"), invalid_input);
  }

  TEST_CASE("optimized keeps a marker per region when asked: the best-ranked candidate that covers them") {
    const Capture c = combination_capture(300, 6, 11, 0.5);
    RegionMap regions;
    regions.regions = {{"a", {"m0", "m1", "m2", "m3"}}, {"b", {"m4", "m5", "m6", "m7", "m8"}}};
    const EvaluationData d = prepare_evaluation(c, regions, {2, 5, 1e-3});
    const InnerCvSelection selection({std::make_shared<FirstK>(), std::make_shared<Alternate>()});
    SelectionConstraints any;
    any.one_per_region = false;
    const ClusteredLayout free = selection.choose(d, 2, any);
    const bool first_wins = detail_of(free, "inner_rmse_mm_first") <= detail_of(free, "inner_rmse_mm_alternate");
    CHECK(free.selected == (first_wins ? std::vector<Index>{0, 1} : std::vector<Index>{0, 4}));
    const ClusteredLayout covered = selection.choose(d, 2, SelectionConstraints{});  // one_per_region by default
    CHECK(covered.selected == std::vector<Index>{0, 4});  // FirstK's {0, 1} leaves region b empty
    CHECK(detail_of(covered, "chosen_candidate") == 1);
    if (first_wins) CHECK(covered.note.find("passed over for leaving a region without a marker: first") != std::string::npos);
    // A layout of one marker cannot cover two regions: the rule is dropped, the best is taken.
    CHECK(selection.choose(d, 1, SelectionConstraints{}).selected.size() == 1);
  }

  TEST_CASE("constraints: honoured by optimized through its honouring candidates - refused by the others") {
    const Capture c = combination_capture(300, 6, 3, 0.3);
    const EvaluationData d = test_data(c);
    SelectionConstraints fixed;
    fixed.fixed_names = {"m7"};
    fixed.forbidden_names = {"m0"};
    const auto optimized = make_method("optimized");
    CHECK(optimized->honours_constraints());
    const MethodComparison cmp(d, true);
    const MethodRow r = cmp.run(*optimized, {3}, fixed).front();
    CHECK(r.honours_constraints);
    const auto has = [](const std::vector<Index>& v, Index j) { return std::find(v.begin(), v.end(), j) != v.end(); };
    CHECK(has(r.layout.selected, 7));
    CHECK_FALSE(has(r.layout.selected, 0));
    for (const auto& l : r.nested_layouts) {
      CHECK(has(l, 7));
      CHECK_FALSE(has(l, 0));
    }
    // Only the candidates that honour constraints competed.
    bool qr_detail = false;
    for (const auto& [key, v] : r.layout.details) qr_detail = qr_detail || key == "inner_rmse_mm_qr";
    CHECK_FALSE(qr_detail);
    CHECK_THROWS_WITH_AS(cmp.run(QrMethod(), {3}, fixed), doctest::Contains("[optimark.select.unsupported]"), invalid_input);
    const InnerCvSelection qr_only({std::make_shared<QrMethod>()});
    CHECK_THROWS_WITH_AS(qr_only.choose(d, 3, fixed), doctest::Contains("[optimark.select.unsupported]"), invalid_input);
    // No restriction: every method may run.
    CHECK_NOTHROW(check_constraints(QrMethod(), SelectionConstraints{}));
  }

  TEST_CASE("random draws: every statistic is the mean over the draws - per region too") {
    Capture c = combination_capture(200, 5, 5, 0.3);
    RegionMap regions;
    regions.regions = {{"a", {"m0", "m1", "m2", "m3"}}, {"b", {"m4", "m5", "m6", "m7"}}};
    const EvaluationData d = prepare_evaluation(c, regions, {2, 5, 1e-3});
    const MethodComparison cmp(d, true);
    std::vector<std::unique_ptr<LayoutMethod>> draws;
    draws.push_back(std::make_unique<RandomMethod>(1));
    draws.push_back(std::make_unique<RandomMethod>(9));
    const MethodRow mean = cmp.run_draws(draws, {2}).front();
    const MethodRow a = cmp.run(RandomMethod(1), {2}).front(), b = cmp.run(RandomMethod(9), {2}).front();
    REQUIRE(a.layout.selected != b.layout.selected);  // else the test shows nothing
    CHECK(mean.draws == 2);
    CHECK(mean.layout.selected == a.layout.selected);  // the first draw's, labelled so in the report
    const auto avg = [](double x, double y) { return doctest::Approx((x + y) / 2).epsilon(1e-12); };
    CHECK(mean.linear.overall.rmse_mm == avg(a.linear.overall.rmse_mm, b.linear.overall.rmse_mm));
    CHECK(mean.linear.overall.p95_mm == avg(a.linear.overall.p95_mm, b.linear.overall.p95_mm));
    CHECK(mean.linear.overall.max_mm == avg(a.linear.overall.max_mm, b.linear.overall.max_mm));
    CHECK(mean.influence.overall.rmse_mm == avg(a.influence.overall.rmse_mm, b.influence.overall.rmse_mm));
    CHECK(mean.influence.overall.p95_mm == avg(a.influence.overall.p95_mm, b.influence.overall.p95_mm));
    CHECK(mean.influence.overall.max_mm == avg(a.influence.overall.max_mm, b.influence.overall.max_mm));
    REQUIRE(mean.linear.per_region.size() == 2);
    for (std::size_t g = 0; g < 2; ++g) {
      CHECK(mean.linear.per_region[g].p95_mm == avg(a.linear.per_region[g].p95_mm, b.linear.per_region[g].p95_mm));
      CHECK(mean.influence.per_region[g].rmse_mm ==
            avg(a.influence.per_region[g].rmse_mm, b.influence.per_region[g].rmse_mm));
    }
    CHECK(mean.nested_rmse == avg(a.nested_rmse, b.nested_rmse));
    CHECK(mean.nested_rmse_influence == avg(a.nested_rmse_influence, b.nested_rmse_influence));
    REQUIRE(mean.nested_block_rmse.size() == 5);
    REQUIRE(a.nested_block_rmse.size() == 5);
    for (std::size_t blk = 0; blk < 5; ++blk)
      CHECK(mean.nested_block_rmse[blk] == avg(a.nested_block_rmse[blk], b.nested_block_rmse[blk]));
    CHECK(mean.rmse_sd == doctest::Approx(std::abs(a.linear.overall.rmse_mm - b.linear.overall.rmse_mm) / std::sqrt(2.0)));
    // Random never looks at the motion: nested linear = plain.
    CHECK(a.nested_rmse == doctest::Approx(a.linear.overall.rmse_mm).epsilon(1e-9));
  }

  TEST_CASE("the error target: the smallest K whose nested error meets it") {
    const Capture c = combination_capture(300, 9, 13, 0.4);
    const EvaluationData d = test_data(c);
    const MethodComparison cmp(d, true);
    const QrMethod qr;
    const std::vector<MethodRow> path = cmp.run(qr, {1, 2, 3, 4, 5, 6, 7, 8});
    const double target = path[3].nested_rmse * 1.0001;  // K = 4 meets it
    const TargetedLayout t = smallest_layout(cmp, qr, target, 8);
    REQUIRE(t.met);
    const Index k = Index(t.row.layout.selected.size());
    CHECK(t.row.nested_rmse <= target);
    CHECK(t.row.nested_rmse == path[std::size_t(k - 1)].nested_rmse);
    // The bisection's promise: every K tried below the answer misses, K - 1 was tried.
    bool below_tried = false;
    for (const auto& [kk, e] : t.tried) {
      CHECK(e == path[std::size_t(kk - 1)].nested_rmse);
      if (kk < k) CHECK(e > target);
      below_tried = below_tried || kk == k - 1;
    }
    CHECK((k == 1 || below_tried));
    // Out of reach: not met, the largest layout allowed.
    const TargetedLayout none = smallest_layout(cmp, qr, 1e-9, 5);
    CHECK_FALSE(none.met);
    CHECK(none.row.layout.selected.size() == 5);
    CHECK_THROWS_WITH_AS(smallest_layout(MethodComparison(d, false), qr, 1.0, 5),
                         doctest::Contains("[optimark.select.max_rmse]"), invalid_input);
    CHECK_THROWS_WITH_AS(smallest_layout(cmp, qr, -1, 5), doctest::Contains("[optimark.select.max_rmse]"), invalid_input);
  }

  TEST_CASE("the seed method through the seam is the layout's own - with its own clusters") {
    const Capture c = combination_capture(300, 9, 17, 0.4);
    const EvaluationData d = prepare_evaluation(c, RegionMap::single(c), {1, 5, 1e-6});
    const SeedMethod seed(c, RegionMap::single(c));
    LayoutParameters p;
    p.stride = 1;
    p.target_count = 4;
    const LayoutResult direct = LayoutOptimizer<>(p).run(c, RegionMap::single(c));
    const ClusteredLayout l = seed.choose(d, 4, {});
    REQUIRE(l.selected.size() == direct.layout.size());
    for (std::size_t i = 0; i < l.selected.size(); ++i) CHECK(d.markers[std::size_t(l.selected[i])] == direct.layout[i].name);
    const Clustering& cl = direct.regions.front().clustering;
    for (std::size_t k = 0; k < cl.clusters.size(); ++k)
      for (Index member : cl.clusters[k].members) CHECK(l.owner[std::size_t(member)] == Index(k));
    CHECK(detail_of(l, "refinement") == direct.refinement);
  }

  TEST_CASE("the registry: every built-in method by name") {
    const Capture c = combination_capture(120, 3, 1);
    MethodSettings s;
    s.capture = &c;
    s.regions = RegionMap::single(c);
    for (const auto& name : method_names()) CHECK(make_method(name, s)->name() == name);
    CHECK_THROWS_WITH_AS(make_method("magic", s), doctest::Contains("[optimark.select.unknown_method]"), invalid_input);
    CHECK_THROWS_WITH_AS(make_method("seed"), doctest::Contains("[optimark.select.seed]"), invalid_input);
    CHECK_FALSE(make_method("random")->looks_at_motion());
    CHECK(make_method("variance")->honours_constraints());
    CHECK_FALSE(make_method("kmedoids")->honours_constraints());
  }

  TEST_CASE("evaluate_methods: each method's own comparison rows - K-major - its refusals first") {
    const Capture c = combination_capture(300, 6, 5, 0.4);
    const RegionMap regions = RegionMap::single(c);
    const EvaluationData d = test_data(c);
    EvaluationRequest q;
    q.methods = {"qr", "random", "variance"};
    q.counts = {3, 2};
    q.draws = 2;
    q.seed = 7;
    q.nested = true;
    const EvaluationRun run = evaluate_methods(c, regions, d, q);
    // The definition: each method through MethodComparison alone, then interleaved by K.
    const MethodComparison cmp(d, true);
    const std::vector<MethodRow> qr = cmp.run(QrMethod(), {3, 2});
    std::vector<std::unique_ptr<LayoutMethod>> draws;
    draws.push_back(std::make_unique<RandomMethod>(7));
    draws.push_back(std::make_unique<RandomMethod>(8));
    const std::vector<MethodRow> random = cmp.run_draws(draws, {3, 2});
    const std::vector<MethodRow> variance = cmp.run(VarianceMethod(), {3, 2}, run.constraints);
    const std::vector<const MethodRow*> want = {&qr[0], &random[0], &variance[0], &qr[1], &random[1], &variance[1]};
    REQUIRE(run.rows.size() == want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      CAPTURE(i);
      CHECK(run.rows[i].method == want[i]->method);
      CHECK(run.rows[i].requested == want[i]->requested);
      CHECK(run.rows[i].layout.selected == want[i]->layout.selected);
      CHECK(run.rows[i].linear.overall.rmse_mm == want[i]->linear.overall.rmse_mm);
      CHECK(run.rows[i].nested_rmse == want[i]->nested_rmse);
    }
    // The recommendation: per K, the least nested error among the rows.
    REQUIRE(run.recommended.size() == 2);
    for (std::size_t k = 0; k < 2; ++k) {
      const MethodRow* best = want[3 * k];
      for (std::size_t j = 3 * k; j < 3 * k + 3; ++j)
        if (want[j]->nested_rmse < best->nested_rmse) best = want[j];
      CHECK(run.recommended[k].method == best->method);
      CHECK(run.recommended[k].k == q.counts[k]);
    }
    // Refused before any work.
    EvaluationRequest bad = q;
    bad.methods = {"qr", "magic"};
    CHECK_THROWS_WITH_AS(evaluate_methods(c, regions, d, bad), doctest::Contains("[optimark.select.unknown_method]"),
                         invalid_input);
    bad = q;
    bad.counts = {10};  // 9 markers
    CHECK_THROWS_WITH_AS(evaluate_methods(c, regions, d, bad), doctest::Contains("[optimark.evaluate.count]"),
                         invalid_input);
    bad = q;
    bad.methods = {"qr"};
    bad.constraints.fixed_names = {c.marker_names[0]};
    CHECK_THROWS_WITH_AS(evaluate_methods(c, regions, d, bad), doctest::Contains("[optimark.evaluate.constraints]"),
                         invalid_input);
    bad = q;
    bad.draws = 0;
    CHECK_THROWS_WITH_AS(evaluate_methods(c, regions, d, bad), doctest::Contains("[optimark.evaluate.draws]"),
                         invalid_input);
  }
}
