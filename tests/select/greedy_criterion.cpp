// select/greedy.hpp's GramCvCriterion: the O(p^3) rewrite of linear_cv_sse (gram_cv.hpp, itself
// tested against the frame-by-frame definition in evaluate.cpp) agrees with it on every layout
// of 1 to 3 markers of 7, on the training blocks of a fold too, and with a ridge that matters;
// and its one-call form for a greedy step (sse_extended) agrees with sse() of each extension.
#include <doctest/doctest.h>

#include <optimark/eval/gram_cv.hpp>
#include <optimark/select/greedy.hpp>

#include <algorithm>
#include <random>

using namespace optimark;

namespace {
EvaluationData moving_data(Index m, Index n, unsigned seed, double ridge) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  EvaluationData d;
  d.protocol.ridge = ridge;
  for (Index j = 0; j < m; ++j) d.markers.push_back("m" + std::to_string(j));
  d.region.assign(std::size_t(m), 0);
  d.regions = {"all"};
  for (Index t = 0; t < n; ++t) d.frames.push_back(t);
  Eigen::MatrixXd mix(3, 3 * m);
  for (Index i = 0; i < mix.size(); ++i) mix(i) = g(rng);
  d.displacement.resize(n, 3 * m);
  Eigen::RowVectorXd z = Eigen::RowVectorXd::Zero(3);
  for (Index t = 0; t < n; ++t) {
    for (Index i = 0; i < 3; ++i) z(i) = 0.8 * z(i) + g(rng);
    d.displacement.row(t) = z * mix;
    for (Index c = 0; c < 3 * m; ++c) d.displacement(t, c) += 0.2 * g(rng) + 5.0;  // an offset: the intercept matters
  }
  for (Index b = 0; b <= d.protocol.folds; ++b) d.fold_begin.push_back(b * n / d.protocol.folds);
  return d;
}
}  // namespace

TEST_SUITE("select") {
  TEST_CASE("greedy's GramCvCriterion equals linear_cv_sse on every small layout") {
    for (double ridge : {1e-6, 0.1}) {
      const EvaluationData d = moving_data(7, 45, 4, ridge);
      const FoldGrams all = fold_grams(d);
      // Rounding apart: measured up to 2e-9 relative at the protocol's ridge 1e-6 (the two
      // orders of the arithmetic on a nearly singular C_AA), 2e-12 at 0.1.
      const double tol = ridge < 1e-3 ? 1e-8 : 1e-10;
      for (const FoldGrams& g : {all, without_block(all, 2)}) {
        const GramCvCriterion fast(g);
        Index layouts = 0;
        for (Index a = 0; a < 7; ++a) {
          CHECK(fast.sse({a}) == doctest::Approx(linear_cv_sse(g, {a})).epsilon(tol));
          for (Index b = a + 1; b < 7; ++b) {
            CHECK(fast.sse({a, b}) == doctest::Approx(linear_cv_sse(g, {a, b})).epsilon(tol));
            for (Index c = b + 1; c < 7; ++c) {
              CHECK(fast.sse({c, a, b}) == doctest::Approx(linear_cv_sse(g, {c, a, b})).epsilon(tol));
              ++layouts;
            }
          }
        }
        CHECK(layouts == 35);
      }
    }
  }

  TEST_CASE("greedy's criterion gives the same value whatever it was asked before") {
    // Its rows of C C and C T are computed when first needed and kept: a criterion that has
    // already scored other layouts (and cached their rows) must give bit for bit the value of a
    // fresh one, for sse() and for a greedy step's sse_extended(), pairs included.
    const EvaluationData d = moving_data(7, 45, 4, 1e-6);
    const FoldGrams g = fold_grams(d);
    const GramCvCriterion warmed(g);
    for (Index a = 0; a < 7; ++a) (void)warmed.sse({a, (a + 3) % 7});
    (void)warmed.sse_extended({6}, {{0}, {1, 2}});
    const std::vector<std::vector<Index>> units{{0}, {4}, {5, 6}, {2, 4}};
    const std::vector<Index> sel{1, 3};
    CHECK(GramCvCriterion(g).sse({5, 1, 2}) == warmed.sse({5, 1, 2}));
    const std::vector<double> fresh = GramCvCriterion(g).sse_extended(sel, units), again = warmed.sse_extended(sel, units);
    REQUIRE(fresh.size() == units.size());
    for (std::size_t u = 0; u < units.size(); ++u) CHECK(fresh[u] == again[u]);
  }

  TEST_CASE("greedy's one-call criterion of every extension equals sse() of each") {
    // sse_extended(A, units) (the eigen-basis bordered form a greedy step uses) against sse(A + u)
    // for every unit u: single markers and two pairs, after layouts of 0, 1 and 2 markers, on
    // all blocks and on a fold's training blocks, with the protocol's ridge and one that matters.
    for (double ridge : {1e-6, 0.1}) {
      const EvaluationData d = moving_data(7, 45, 4, ridge);
      const FoldGrams all = fold_grams(d);
      const double tol = ridge < 1e-3 ? 1e-8 : 1e-10;
      std::vector<std::vector<Index>> units;
      for (Index j = 0; j < 7; ++j) units.push_back({j});
      units.push_back({5, 6});
      units.push_back({2, 4});
      for (const FoldGrams& g : {all, without_block(all, 1)}) {
        const GramCvCriterion criterion(g);
        Index checked = 0;
        for (const std::vector<Index>& sel : {std::vector<Index>{}, std::vector<Index>{3}, std::vector<Index>{1, 0}}) {
          const std::vector<double> fast = criterion.sse_extended(sel, units);
          REQUIRE(fast.size() == units.size());
          for (std::size_t u = 0; u < units.size(); ++u) {
            std::vector<Index> layout = sel;
            bool repeats = false;
            for (Index k : units[u]) {
              repeats = repeats || std::find(sel.begin(), sel.end(), k) != sel.end();
              layout.push_back(k);
            }
            if (repeats) continue;
            CHECK(fast[u] == doctest::Approx(criterion.sse(layout)).epsilon(tol));
            ++checked;
          }
        }
        CHECK(checked == 9 + 8 + 7);  // 9 units; {3} leaves 8 (unit {3} repeats it), {1, 0} leaves 7
      }
    }
  }
}
