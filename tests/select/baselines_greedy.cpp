// select/baselines.hpp and select/greedy.hpp by hand: QR pivoting, farthest-point order,
// k-medoids, the random baseline's seed, greedy's steps, rules and error target, and nested
// greedy checked frame by frame against the definition.
#include <doctest/doctest.h>

#include <Eigen/QR>
#include <optimark/eval.hpp>
#include <optimark/select/baselines.hpp>
#include <optimark/select/greedy.hpp>

#include <random>

using namespace optimark;

#include "eval/eval_support.hpp"

TEST_SUITE("select") {
  TEST_CASE("QR pivoting picks the obvious columns - agrees with Eigen's column pivoting") {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3, 3);
    a(0, 0) = 1;
    a(1, 1) = 5;
    a(2, 2) = 3;
    CHECK(qr_pivots(a, 3) == std::vector<Index>{1, 2, 0});
    // A column parallel to a chosen one has no residual left.
    Eigen::MatrixXd b(2, 3);
    b << 4, 2, 0, 0, 0, 1;
    CHECK(qr_pivots(b, 2) == std::vector<Index>{0, 2});
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0, 1);
    Eigen::MatrixXd r(9, 14);
    for (Index i = 0; i < r.size(); ++i) r(i) = n(rng);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(r);
    const auto piv = qr_pivots(r, 6);
    for (Index i = 0; i < 6; ++i) CHECK(piv[std::size_t(i)] == qr.colsPermutation().indices()(i));
    // Blocks of 3: block 1 holds the largest columns.
    Eigen::MatrixXd blk = Eigen::MatrixXd::Identity(6, 6);
    blk.block(3, 3, 3, 3) *= 2;
    CHECK(qr_pivots(blk, 2, 3) == std::vector<Index>{1, 0});
    CHECK_THROWS_WITH_AS(qr_pivots(blk, 2, 4), doctest::Contains("[optimark.baselines.block]"), invalid_input);
    CHECK_THROWS_WITH_AS(qr_pivots(blk, 3, 3), doctest::Contains("[optimark.baselines.count]"), invalid_input);
    // On the displacement of a capture: 3 markers explain everything, so they come first
    // (each carries 3 independent coordinates).
    const Capture c = combination_capture(300, 2, 9);
    const EvaluationData d = prepare_evaluation(c, RegionMap::single(c), EvaluationProtocol{1, 5, 1e-6});
    CHECK(qr_markers(d.displacement, 3).size() == 3);
  }

  TEST_CASE("farthest-point order by hand") {
    Eigen::MatrixXd p = Eigen::MatrixXd::Zero(4, 3);
    p.col(0) << 0, 1, 2, 10;  // centroid 3.25: farthest 10, then 0, then 2 (min distance 2), then 1
    CHECK(farthest_point_order(p, 4) == std::vector<Index>{3, 0, 2, 1});
    CHECK(farthest_point_order(p, 2) == std::vector<Index>{3, 0});
    CHECK_THROWS_WITH_AS(farthest_point_order(p, 5), doctest::Contains("[optimark.baselines.count]"), invalid_input);
  }

  TEST_CASE("k-medoids on a tiny distance matrix") {
    const std::vector<double> x = {0, 1, 2, 10, 11};
    Eigen::MatrixXd dist(5, 5);
    for (Index i = 0; i < 5; ++i)
      for (Index j = 0; j < 5; ++j) dist(i, j) = std::abs(x[std::size_t(i)] - x[std::size_t(j)]);
    // BUILD: 2 (total 20), then 3 (gain 16, tie with 4: lower index); alternate: 2 -> 1.
    const KMedoidsResult r = k_medoids(dist, 2);
    CHECK(r.medoids == std::vector<Index>{1, 3});
    CHECK(r.assignment == std::vector<Index>{0, 0, 0, 1, 1});
    CHECK(r.cost == doctest::Approx(3));
    CHECK(k_medoids(dist, 1).medoids == std::vector<Index>{2});
    CHECK_THROWS_WITH_AS(k_medoids(Eigen::MatrixXd::Zero(2, 3), 1), doctest::Contains("square"), invalid_input);
  }

  TEST_CASE("random baseline: the same seed gives the same markers") {
    const auto a = random_markers(141, 10, 7), b = random_markers(141, 10, 7), c = random_markers(141, 10, 8);
    CHECK(a == b);
    CHECK(a != c);
    CHECK(a.size() == 10);
    CHECK(std::is_sorted(a.begin(), a.end()));
    CHECK(std::adjacent_find(a.begin(), a.end()) == a.end());
    CHECK(a.back() < 141);
    CHECK(random_markers(5, 5, 1) == std::vector<Index>{0, 1, 2, 3, 4});
    CHECK_THROWS_WITH_AS(random_markers(5, 0, 1), doctest::Contains("[optimark.baselines.count]"), invalid_input);
  }

  TEST_CASE("greedy selection: best first step - region minimum - pairs together - error target") {
    const Capture c = combination_capture(300, 5, 4, 0.2);
    RegionMap regions;
    regions.regions = {{"first", {"m0", "m1", "m3"}}, {"second", {"m2", "m4", "m5"}}, {"third", {"m6", "m7"}}};
    EvaluationProtocol p;
    p.stride = 2;
    const EvaluationData d = prepare_evaluation(c, regions, p);
    GreedySelector plain(d, GreedyOptions{{}, false, false});
    const GreedyResult one = plain.select(1);
    REQUIRE(one.markers.size() == 1);
    for (Index j = 0; j < d.marker_count(); ++j) CHECK(plain.cv_rmse({j}) >= one.cv_rmse[0] - 1e-12);
    const GreedyResult four = plain.select(4);
    CHECK(four.markers.size() == 4);
    CHECK(four.markers[0] == one.markers[0]);
    for (std::size_t i = 1; i < four.cv_rmse.size(); ++i) CHECK(four.cv_rmse[i] <= four.cv_rmse[i - 1] + 1e-12);
    CHECK(plain.cv_rmse(four.markers) == doctest::Approx(evaluate_linear(d, four.markers).overall.rmse_mm).epsilon(1e-8));

    // Region minimum with K = 3: one per region.
    GreedySelector regional(d, GreedyOptions{{}, false, true});
    const GreedyResult three = regional.select(3);
    REQUIRE(three.markers.size() == 3);
    std::vector<Index> seen;
    for (Index j : three.markers) seen.push_back(d.region[std::size_t(j)]);
    std::sort(seen.begin(), seen.end());
    CHECK(seen == std::vector<Index>{0, 1, 2});
    CHECK(three.region_minimum_met);
    CHECK_FALSE(regional.select(2).region_minimum_met);

    // Pairs chosen together (m6 with m7, m0 with m1), K = 3 never splits a pair.
    GreedySelector sym(d, GreedyOptions{{{d.find("m6"), d.find("m7")}, {d.find("m0"), d.find("m1")}}, true, false});
    for (Index k : {Index(3), Index(5)}) {
      const GreedyResult r = sym.select(k);
      CHECK(Index(r.markers.size()) == k);
      const auto in = [&](const char* n) { return std::find(r.markers.begin(), r.markers.end(), d.find(n)) != r.markers.end(); };
      CHECK(in("m6") == in("m7"));
      CHECK(in("m0") == in("m1"));
    }

    // Error target: the smallest greedy prefix.
    const GreedyResult target = plain.select_until(four.cv_rmse[1] * 1.0000001, 8);
    CHECK(target.target_met);
    CHECK(target.markers.size() == 2);
    CHECK_FALSE(plain.select_until(1e-9, 2).target_met);
    CHECK_THROWS_WITH_AS(plain.select_until(-1, 2), doctest::Contains("[optimark.select.max_rmse]"), invalid_input);
    CHECK_THROWS_WITH_AS(plain.select(99), doctest::Contains("[optimark.select.count]"), invalid_input);
  }

  TEST_CASE("nested greedy: selection on the training blocks only - checked frame by frame") {
    const Capture c = combination_capture(300, 6, 5, 0.3);
    EvaluationProtocol p;
    p.stride = 2;
    p.ridge = 1e-3;
    const EvaluationData d = prepare_evaluation(c, RegionMap::single(c), p);
    const GreedyOptions o{{}, false, false};
    const NestedGreedyResult r = nested_greedy(d, 2, o);
    REQUIRE(r.layouts.size() == 5);
    const Index folds = p.folds;
    const auto block_sse = [&](const std::vector<Index>& sel, Index test, const std::vector<Index>& out) {
      return definition_block_sse(d, sel, test, out);
    };
    double outer = 0;
    for (Index b = 0; b < folds; ++b) {
      CAPTURE(b);
      REQUIRE(r.layouts[std::size_t(b)].size() == 2);
      // The first marker minimises the inner cross-validated error, which never sees block b.
      Index best = -1;
      double best_sse = 0;
      for (Index j = 0; j < d.marker_count(); ++j) {
        double sse = 0;
        for (Index c2 = 0; c2 < folds; ++c2)
          if (c2 != b) sse += block_sse({j}, c2, {b, c2});
        if (best < 0 || sse < best_sse) best = j, best_sse = sse;
      }
      CHECK(r.layouts[std::size_t(b)][0] == best);
      outer += block_sse(r.layouts[std::size_t(b)], b, {b});
    }
    CHECK(r.rmse == doctest::Approx(std::sqrt(outer / double(d.frame_count() * d.marker_count()))).epsilon(1e-8));
    // With every marker taken there is nothing to choose: nested = the plain cross-validated error.
    // One NestedGreedy serves several K (each fold's path shared): the same layouts.
    NestedGreedy shared(d, o);
    (void)shared.select(4);
    const NestedGreedyResult again = shared.select(2);
    CHECK(again.layouts == r.layouts);
    CHECK(again.rmse == r.rmse);
    const NestedGreedyResult all = nested_greedy(d, d.marker_count(), o);
    CHECK(all.rmse == doctest::Approx(GreedySelector(d, o).cv_rmse(all.layouts[0])).epsilon(1e-9));
    CHECK_THROWS_WITH_AS(without_block(fold_grams(d), 5), doctest::Contains("[optimark.evaluate.nested]"), invalid_input);
  }
}
