// select/optimizer.hpp: the conditional-variance criterion against its direct formula written
// out here (loops and a full-pivot inverse) on every 3-of-8 subset, the greedy's first pick and
// the exchange's local optimality by brute force, every constraint, every contradiction,
// determinism.
#include <doctest/doctest.h>

#include <Eigen/LU>
#include <optimark/select/optimizer.hpp>

#include <algorithm>
#include <random>

using namespace optimark;

namespace {
/// M markers, N frames: a few latent motions mixed into every marker plus noise, so that the
/// markers are correlated but none is a copy of another. regions: marker j in region[j].
EvaluationData small_data(Index m, Index n, unsigned seed, std::vector<Index> region = {},
                          std::vector<std::string> regions = {"all"}) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  EvaluationData d;
  for (Index j = 0; j < m; ++j) {
    d.markers.push_back("m" + std::to_string(j));
    d.capture_index.push_back(j);
  }
  d.region = region.empty() ? std::vector<Index>(std::size_t(m), 0) : region;
  d.regions = regions;
  for (Index t = 0; t < n; ++t) d.frames.push_back(t);
  d.rest = Eigen::MatrixXd::Zero(m, 3);
  Eigen::MatrixXd mix(4, 3 * m);
  for (Index i = 0; i < mix.size(); ++i) mix(i) = g(rng);
  d.displacement.resize(n, 3 * m);
  for (Index t = 0; t < n; ++t) {
    Eigen::RowVectorXd z(4);
    for (Index i = 0; i < 4; ++i) z(i) = g(rng);
    d.displacement.row(t) = z * mix;
    for (Index c = 0; c < 3 * m; ++c) d.displacement(t, c) += 0.3 * g(rng);
  }
  d.displacement.row(0).setZero();  // the rest frame
  for (Index b = 0; b <= 5; ++b) d.fold_begin.push_back(b * n / 5);
  d.similarity = Eigen::MatrixXd::Identity(m, m);
  return d;
}

/// The criterion by its definition: S by loops, F = tr(S) - tr(S_{:,A} (S_AA + delta I)^{-1} S_{A,:}),
/// delta = 0.01 tr(S) / q, the inverse by full-pivot LU.
double naive_f(const EvaluationData& d, const std::vector<Index>& sel, double ridge_relative = 0.01) {
  const Index n = d.displacement.rows(), q = d.displacement.cols();
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(q);
  for (Index t = 0; t < n; ++t)
    for (Index c = 0; c < q; ++c) mean(c) += d.displacement(t, c) / double(n);
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(q, q);
  for (Index a = 0; a < q; ++a)
    for (Index b = 0; b < q; ++b) {
      double acc = 0;
      for (Index t = 0; t < n; ++t) acc += (d.displacement(t, a) - mean(a)) * (d.displacement(t, b) - mean(b));
      s(a, b) = acc / double(n);
    }
  double trace = 0;
  for (Index c = 0; c < q; ++c) trace += s(c, c);
  const double delta = ridge_relative * trace / double(q);
  std::vector<Index> cols;
  for (Index j : sel)
    for (Index a = 0; a < 3; ++a) cols.push_back(3 * j + a);
  const Index p = Index(cols.size());
  if (p == 0) return trace;
  Eigen::MatrixXd saa(p, p), sqa(q, p);
  for (Index i = 0; i < p; ++i) {
    for (Index k = 0; k < p; ++k) saa(i, k) = s(cols[std::size_t(i)], cols[std::size_t(k)]) + (i == k ? delta : 0);
    for (Index c = 0; c < q; ++c) sqa(c, i) = s(c, cols[std::size_t(i)]);
  }
  const Eigen::MatrixXd inv = saa.fullPivLu().inverse();
  double explained = 0;
  for (Index c = 0; c < q; ++c) explained += (sqa.row(c) * inv * sqa.row(c).transpose())(0, 0);
  return trace - explained;
}

bool contains(const std::vector<Index>& v, Index x) { return std::find(v.begin(), v.end(), x) != v.end(); }
}  // namespace

TEST_SUITE("select") {
  TEST_CASE("optimizer: the criterion equals its direct formula on every 3-of-8 subset") {
    const EvaluationData d = small_data(8, 60, 3);
    const ConditionalVarianceSelector sel(d);
    Index subsets = 0;
    for (Index a = 0; a < 8; ++a)
      for (Index b = a + 1; b < 8; ++b)
        for (Index c = b + 1; c < 8; ++c) {
          const double f = naive_f(d, {a, b, c});
          CHECK(sel.objective({a, b, c}) == doctest::Approx(f).epsilon(1e-10));
          CHECK(sel.objective({c, a, b}) == doctest::Approx(f).epsilon(1e-10));  // order-free
          ++subsets;
        }
    CHECK(subsets == 56);
    CHECK(sel.objective({}) == doctest::Approx(naive_f(d, {})).epsilon(1e-12));
    // The layout's reported objective is F of its markers, and the greedy's is F of its own.
    ConditionalVarianceOptions greedy_only;
    greedy_only.max_exchange_passes = 0;
    for (Index k = 1; k <= 4; ++k) {
      const OptimizedLayout l = ConditionalVarianceSelector(d, {}, greedy_only).select(k);
      CHECK(Index(l.markers.size()) == k);
      CHECK(l.objective_mm2 == doctest::Approx(naive_f(d, l.markers)).epsilon(1e-10));
      CHECK(l.greedy_objective_mm2 == doctest::Approx(l.objective_mm2).epsilon(1e-12));
      CHECK(l.total_variance_mm2 == doctest::Approx(naive_f(d, {})).epsilon(1e-12));
    }
  }

  TEST_CASE("optimizer: the greedy's first pick is the best single marker - its second the best given the first") {
    for (unsigned seed : {1u, 2u, 5u}) {
      const EvaluationData d = small_data(8, 50, seed);
      ConditionalVarianceOptions o;
      o.max_exchange_passes = 0;
      const OptimizedLayout l = ConditionalVarianceSelector(d, {}, o).select(2);
      Index best = -1;
      double best_f = 0;
      for (Index j = 0; j < 8; ++j)
        if (best < 0 || naive_f(d, {j}) < best_f) best_f = naive_f(d, {best = j});
      CHECK(l.markers[0] == best);
      Index second = -1;
      double second_f = 0;
      for (Index j = 0; j < 8; ++j)
        if (j != best && (second < 0 || naive_f(d, {best, j}) < second_f)) second_f = naive_f(d, {best, second = j});
      CHECK(l.markers[1] == second);
    }
  }

  TEST_CASE("optimizer: after the exchange no single swap improves - brute force") {
    Index exchanges = 0;
    for (unsigned seed : {3u, 4u, 7u, 11u})
      for (Index k : {2, 3, 4}) {
        const EvaluationData d = small_data(8, 50, seed);
        const OptimizedLayout l = ConditionalVarianceSelector(d).select(k);
        REQUIRE(Index(l.markers.size()) == k);
        const double f = naive_f(d, l.markers);
        CHECK(l.objective_mm2 == doctest::Approx(f).epsilon(1e-10));
        CHECK(l.objective_mm2 <= l.greedy_objective_mm2 * (1 + 1e-12));
        exchanges += l.exchanges;
        for (std::size_t i = 0; i < l.markers.size(); ++i)
          for (Index j = 0; j < 8; ++j) {
            if (contains(l.markers, j)) continue;
            std::vector<Index> swapped = l.markers;
            swapped[i] = j;
            CHECK(naive_f(d, swapped) >= f * (1 - 1e-9));
          }
      }
    CHECK(exchanges > 0);  // the exchange ran somewhere, so the check above saw its result
  }

  TEST_CASE("optimizer: fixed - forbidden - region minimum - pairs are honoured") {
    const std::vector<Index> region = {0, 0, 0, 0, 0, 0, 1, 1};
    const EvaluationData d = small_data(8, 60, 9, region, {"upper", "lower"});
    // Fixed, by name and by index: in the layout, first, whatever their variance.
    SelectionConstraints c;
    c.fixed_names = {"m5"};
    c.fixed = {2};
    const OptimizedLayout lf = ConditionalVarianceSelector(d, c).select(4);
    CHECK(lf.markers.size() == 4);
    CHECK(lf.markers[0] == 2);
    CHECK(lf.markers[1] == 5);
    // Forbidden: never chosen, even at K = every allowed marker.
    SelectionConstraints f;
    f.forbidden_names = {"m0", "m1"};
    f.forbidden = {7};
    for (Index k = 1; k <= 5; ++k) {
      const OptimizedLayout l = ConditionalVarianceSelector(d, f).select(k);
      CHECK(Index(l.markers.size()) == k);
      for (Index j : {0, 1, 7}) CHECK(!contains(l.markers, j));
    }
    // The forbidden best single marker is replaced by the best allowed one.
    Index best = 0;
    for (Index j = 1; j < 8; ++j)
      if (naive_f(d, {j}) < naive_f(d, {best})) best = j;
    SelectionConstraints nb;
    nb.forbidden = {best};
    CHECK(!contains(ConditionalVarianceSelector(d, nb).select(1).markers, best));
    // Explicit region minimum: two in "lower" (markers 6, 7), four in "upper".
    SelectionConstraints rm;
    rm.region_minimum = {0, 2};
    for (Index k = 2; k <= 5; ++k) {
      const OptimizedLayout l = ConditionalVarianceSelector(d, rm).select(k);
      CHECK(contains(l.markers, 6));
      CHECK(contains(l.markers, 7));
      CHECK(l.region_minimum_met);
    }
    rm.region_minimum = {4, 0};
    const OptimizedLayout l4 = ConditionalVarianceSelector(d, rm).select(4);
    for (Index j : l4.markers) CHECK(region[std::size_t(j)] == 0);
    // The one-per-region rule: both regions from K = 2; dropped (and said) at K = 1.
    for (Index k = 2; k <= 5; ++k) {
      const OptimizedLayout l = ConditionalVarianceSelector(d).select(k);
      bool upper = false, lower = false;
      for (Index j : l.markers) (region[std::size_t(j)] == 0 ? upper : lower) = true;
      CHECK((upper && lower));
      CHECK(l.region_minimum_met);
    }
    // Without the rule, the layout may differ; with it off and one region it is the plain optimum.
    SelectionConstraints none;
    none.one_per_region = false;
    CHECK(ConditionalVarianceSelector(d, none).select(3).region_minimum_met);
    // Pairs: (0, 1) and (3, 4) both or neither; a fixed marker fixes its pair.
    SelectionConstraints p;
    p.pairs = {{0, 1}, {3, 4}};
    p.symmetric = true;
    for (Index k = 1; k <= 6; ++k) {
      const OptimizedLayout l = ConditionalVarianceSelector(d, p).select(k);
      CHECK(Index(l.markers.size()) <= k);
      CHECK(Index(l.markers.size()) >= k - 1);  // one slot left with only pairs: K - 1
      CHECK(contains(l.markers, 0) == contains(l.markers, 1));
      CHECK(contains(l.markers, 3) == contains(l.markers, 4));
    }
    p.fixed = {4};
    const OptimizedLayout lp = ConditionalVarianceSelector(d, p).select(3);
    CHECK(lp.markers[0] == 3);
    CHECK(lp.markers[1] == 4);
    // A forbidden marker drops its pair.
    p.fixed.clear();
    p.forbidden = {1};
    for (Index k = 1; k <= 6; ++k) {
      const OptimizedLayout l = ConditionalVarianceSelector(d, p).select(k);
      CHECK(!contains(l.markers, 0));
      CHECK(!contains(l.markers, 1));
    }
  }

  TEST_CASE("optimizer: contradictions are refused with stable ids") {
    const std::vector<Index> region = {0, 0, 0, 0, 0, 0, 1, 1};
    const EvaluationData d = small_data(8, 40, 2, region, {"upper", "lower"});
    SelectionConstraints c;
    c.fixed = {0, 1, 2};
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, c).select(2), doctest::Contains("[optimark.select.fixed_count]"),
                         invalid_input);
    CHECK(ConditionalVarianceSelector(d, c).select(3).markers == std::vector<Index>{0, 1, 2});
    c.forbidden_names = {"m1"};
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, c), doctest::Contains("[optimark.select.fixed_forbidden]"),
                         invalid_input);
    SelectionConstraints pf;  // fixed and forbidden halves of one pair
    pf.pairs = {{0, 1}};
    pf.symmetric = true;
    pf.fixed = {0};
    pf.forbidden = {1};
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, pf), doctest::Contains("[optimark.select.fixed_forbidden]"),
                         invalid_input);
    SelectionConstraints u;
    u.fixed_names = {"nose_tip"};
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, u), doctest::Contains("[optimark.select.unknown_marker]"),
                         invalid_input);
    u.fixed_names.clear();
    u.forbidden = {8};
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, u), doctest::Contains("[optimark.select.unknown_marker]"),
                         invalid_input);
    SelectionConstraints k;
    k.forbidden = {0, 1, 2};
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, k).select(6), doctest::Contains("[optimark.select.count]"),
                         invalid_input);
    CHECK(ConditionalVarianceSelector(d, k).select(5).markers.size() == 5);
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d).select(0), doctest::Contains("[optimark.select.count]"),
                         invalid_input);
    SelectionConstraints r;
    r.region_minimum = {0, 3};  // "lower" has two markers
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, r), doctest::Contains("[optimark.select.region_minimum]"),
                         invalid_input);
    r.region_minimum = {0, 2};
    r.fixed = {0, 1};
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, r).select(3), doctest::Contains("[optimark.select.region_minimum]"),
                         invalid_input);
    r.region_minimum = {1};
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, r), doctest::Contains("[optimark.select.region_minimum]"),
                         invalid_input);
    SelectionConstraints bad_pair;
    bad_pair.pairs = {{0, 0}};
    bad_pair.symmetric = true;
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, bad_pair), doctest::Contains("[optimark.select.pairs]"),
                         invalid_input);
    ConditionalVarianceOptions o;
    o.ridge_relative = 0;
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, {}, o), doctest::Contains("[optimark.select.ridge]"),
                         invalid_input);
  }

  TEST_CASE("optimizer: deterministic - and the same layout whatever K was asked before") {
    const EvaluationData d = small_data(8, 60, 21, {0, 0, 0, 1, 1, 1, 1, 1}, {"a", "b"});
    const ConditionalVarianceSelector s1(d), s2(d);
    for (Index k = 1; k <= 6; ++k) {
      const OptimizedLayout a = s1.select(k), b = s2.select(k);
      CHECK(a.markers == b.markers);
      CHECK(a.objective_mm2 == b.objective_mm2);  // bit for bit
      CHECK(conditional_variance_layout(d, k).markers == a.markers);
    }
  }
}
