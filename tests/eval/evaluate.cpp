// eval/*.hpp (protocol ... nested), eval/baselines.hpp, eval/greedy.hpp: the protocol where the answer is known, the fast
// criterion against the frame-by-frame definition, the baselines by hand, determinism.
#include <doctest/doctest.h>

#include <Eigen/QR>
#include <optimark/eval/baselines.hpp>
#include <optimark/svg/eval_svg.hpp>
#include <optimark/eval.hpp>
#include <optimark/eval/greedy.hpp>

#include <random>

using namespace optimark;

#include "eval_support.hpp"

TEST_SUITE("eval") {
  TEST_CASE("protocol: contiguous blocks - rest frame - displacements") {
    const Capture c = combination_capture(115, 2, 1);
    EvaluationProtocol p;
    p.stride = 5;  // 23 kept frames
    const EvaluationData d = prepare_evaluation(c, RegionMap::single(c), p);
    CHECK(d.frame_count() == 23);
    CHECK(d.fold_begin == std::vector<Index>{0, 4, 9, 13, 18, 23});
    CHECK(d.frames[1] == 5);
    CHECK(d.displacement.row(0).norm() == 0);
    CHECK(d.displacement(3, 4) == doctest::Approx(c.positions(15, 4) - c.positions(0, 4)));
    CHECK(d.similarity(0, 0) == doctest::Approx(3));
    p.stride = 20;  // 6 frames < 2 x 5
    CHECK_THROWS_WITH_AS(prepare_evaluation(c, RegionMap::single(c), p),
                         doctest::Contains("[optimark.evaluate.too_few_frames]"), invalid_input);
    p.stride = 5;
    p.folds = 1;
    CHECK_THROWS_WITH_AS(prepare_evaluation(c, RegionMap::single(c), p), doctest::Contains("[optimark.evaluate.folds]"),
                         invalid_input);
    p.folds = 5;
    p.ridge = -1;
    CHECK_THROWS_WITH_AS(prepare_evaluation(c, RegionMap::single(c), p), doctest::Contains("[optimark.evaluate.ridge]"),
                         invalid_input);
  }

  TEST_CASE("linear reconstruction is exact where the answer is known") {
    const Capture c = combination_capture(400, 6, 2);
    EvaluationProtocol p;
    p.stride = 2;
    const EvaluationData d = prepare_evaluation(c, RegionMap::single(c), p);
    // Markers that are linear combinations of the layout markers: linear RMSE ~ 0.
    const auto r = evaluate_linear(d, {0, 1, 2});
    CHECK(r.overall.rmse_mm < 1e-3);
    CHECK(r.overall.samples == d.frame_count() * d.marker_count());
    // A layout of all markers: error 0 (up to the ridge).
    std::vector<Index> all(std::size_t(d.marker_count()));
    for (Index j = 0; j < d.marker_count(); ++j) all[std::size_t(j)] = j;
    CHECK(evaluate_linear(d, all).overall.max_mm < 1e-3);
    // Two of the three sources are not enough.
    CHECK(evaluate_linear(d, {0, 1}).overall.rmse_mm > 0.1);
    // Identity weights on the layout markers reconstruct them exactly; the rest get 0 motion.
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(d.marker_count(), 3);
    for (Index k = 0; k < 3; ++k) w(k, k) = 1;
    const auto infl = evaluate_weights(d, {0, 1, 2}, w);
    CHECK(infl.overall.samples == d.frame_count() * d.marker_count());
    CHECK(infl.overall.rmse_mm > 0);
    CHECK_THROWS_WITH_AS(evaluate_linear(d, {0, 0}), doctest::Contains("[optimark.evaluate.duplicate_marker]"),
                         invalid_input);
    CHECK_THROWS_WITH_AS(evaluate_linear(d, {}), doctest::Contains("[optimark.evaluate.empty_layout]"), invalid_input);
    CHECK_THROWS_WITH_AS(evaluate_weights(d, {0}, w), doctest::Contains("[optimark.evaluate.weights]"), invalid_input);
  }

  TEST_CASE("the Gram criterion equals the frame-by-frame cross-validated error") {
    const Capture c = combination_capture(333, 7, 3, 0.4);
    EvaluationProtocol p;
    p.stride = 3;
    p.ridge = 1e-3;
    const EvaluationData d = prepare_evaluation(c, RegionMap::single(c), p);
    const FoldGrams g = fold_grams(d);
    for (const std::vector<Index>& sel : {std::vector<Index>{4}, std::vector<Index>{0, 5, 9}, std::vector<Index>{2, 1, 8, 3}}) {
      const auto r = evaluate_linear(d, sel);
      const double sse = r.overall.rmse_mm * r.overall.rmse_mm * double(r.overall.samples);
      CHECK(linear_cv_sse(g, sel) == doctest::Approx(sse).epsilon(1e-8));
    }
  }

  TEST_CASE("error statistics by hand") {
    const ErrorStats s = error_stats({4, 1, 3, 2});
    CHECK(s.rmse_mm == doctest::Approx(std::sqrt(7.5)));
    CHECK(s.mean_mm == doctest::Approx(2.5));
    CHECK(s.p95_mm == doctest::Approx(3.85));
    CHECK(s.max_mm == 4);
    CHECK(error_stats({}).samples == 0);
  }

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

  TEST_CASE("nested evaluation: training_data is the protocol on the training frames - nested_linear by the definition") {
    const Capture c = combination_capture(300, 6, 7, 0.3);
    const EvaluationProtocol p{2, 5, 1e-3};
    const EvaluationData d = prepare_evaluation(c, RegionMap::single(c), p);
    REQUIRE(d.fold_begin == std::vector<Index>{0, 30, 60, 90, 120, 150});
    for (Index b : {Index(0), Index(2), Index(4)}) {
      CAPTURE(b);
      const EvaluationData t = training_data(d, b);
      // Hand-derived: the other four blocks, in order, 120 rows.
      CHECK(t.protocol.folds == 4);
      CHECK(t.fold_begin == std::vector<Index>{0, 30, 60, 90, 120});
      REQUIRE(t.frame_count() == 120);
      CHECK(t.frames[0] == (b == 0 ? 60 : 0));  // kept frame 30 (capture frame 60) when block 0 is out
      CHECK(t.rest == d.rest);                  // displacements stay relative to t_0
      const Index r = b == 0 ? 30 : 0;
      CHECK(t.displacement.row(0) == d.displacement.row(r));
      // The similarity is the protocol's, on a capture of these frames alone.
      Capture ct = c;
      ct.positions.resize(t.frame_count(), c.positions.cols());
      for (Index i = 0; i < t.frame_count(); ++i) ct.positions.row(i) = c.positions.row(t.frames[std::size_t(i)]);
      const EvaluationData e = prepare_evaluation(ct, RegionMap::single(ct), EvaluationProtocol{1, 4, p.ridge});
      CHECK((e.similarity - t.similarity).cwiseAbs().maxCoeff() < 1e-12);
      if (b != 0) CHECK((e.displacement - t.displacement).cwiseAbs().maxCoeff() < 1e-9);
    }
    // A fixed layout: nested = the plain cross-validated error.
    const std::vector<Index> fixed = {0, 4};
    const NestedEvaluation same = nested_linear(d, [&](Index) { return fixed; });
    CHECK(same.rmse == doctest::Approx(evaluate_linear(d, fixed).overall.rmse_mm).epsilon(1e-9));
    // A layout per fold: the frame-by-frame definition, block by block; choose sees b in order.
    std::vector<Index> asked;
    const auto per_fold = [&](Index b) {
      asked.push_back(b);
      return std::vector<Index>{b, (b + 3) % d.marker_count()};
    };
    const NestedEvaluation r = nested_linear(d, per_fold);
    CHECK(asked == std::vector<Index>{0, 1, 2, 3, 4});
    double sse = 0;
    REQUIRE(r.block_rmse.size() == std::size_t(p.folds));
    for (Index b = 0; b < p.folds; ++b) {
      CHECK(r.layouts[std::size_t(b)] == per_fold(b));
      const double block = definition_block_sse(d, r.layouts[std::size_t(b)], b, {b});
      sse += block;
      // Each block's own RMSE: its 30 test frames, every marker.
      CHECK(r.block_rmse[std::size_t(b)] == doctest::Approx(std::sqrt(block / double(30 * d.marker_count()))).epsilon(1e-8));
    }
    CHECK(r.rmse == doctest::Approx(std::sqrt(sse / double(d.frame_count() * d.marker_count()))).epsilon(1e-8));
    // The influence mapping, nested: a fixed layout and clusters give the plain error ...
    const ClusteredLayout fixed_l = with_clusters(d, fixed);
    CHECK(nested_influence(d, [&](Index) { return fixed_l; }).rmse ==
          doctest::Approx(evaluate_weights(d, fixed, evaluation_influence(d, fixed, fixed_l.owner)).overall.rmse_mm)
              .epsilon(1e-10));
    // ... and per-fold layouts, clustered on their training frames, the definition frame by frame.
    const auto per_fold_clustered = [&](Index b) {
      const std::vector<Index> sel{b, (b + 3) % d.marker_count()};
      return with_clusters(training_data(d, b), sel);
    };
    const NestedEvaluation ri = nested_influence(d, per_fold_clustered);
    double isse = 0;
    for (Index b = 0; b < p.folds; ++b) {
      const ClusteredLayout l = per_fold_clustered(b);
      const Eigen::MatrixXd w = evaluation_influence(d, l.selected, l.owner);
      for (Index t = d.fold_begin[std::size_t(b)]; t < d.fold_begin[std::size_t(b + 1)]; ++t)
        for (Index j = 0; j < d.marker_count(); ++j) {
          Eigen::RowVector3d e = d.displacement.block<1, 3>(t, 3 * j);
          for (std::size_t k = 0; k < l.selected.size(); ++k)
            e -= w(j, Index(k)) * d.displacement.block<1, 3>(t, 3 * l.selected[k]);
          isse += e.squaredNorm();
        }
    }
    CHECK(ri.rmse == doctest::Approx(std::sqrt(isse / double(d.frame_count() * d.marker_count()))).epsilon(1e-10));
    CHECK(ri.layouts == r.layouts);
    CHECK_THROWS_WITH_AS(nested_linear(d, [](Index) { return std::vector<Index>{0, 0}; }),
                         doctest::Contains("[optimark.evaluate.duplicate_marker]"), invalid_input);
    CHECK_THROWS_WITH_AS(training_data(d, 5), doctest::Contains("[optimark.evaluate.nested]"), invalid_input);
    const EvaluationData two = prepare_evaluation(c, RegionMap::single(c), EvaluationProtocol{2, 2, 1e-3});
    CHECK_THROWS_WITH_AS(training_data(two, 0), doctest::Contains("[optimark.evaluate.nested]"), invalid_input);
  }

  TEST_CASE("influence reconstruction: clusters by correlation - weights over the layout") {
    const Capture c = combination_capture(200, 3, 6);
    const EvaluationData d = prepare_evaluation(c, RegionMap::single(c), EvaluationProtocol{2, 5, 1e-6});
    const std::vector<Index> sel = {0, 1, 2};
    const auto owner = assign_by_correlation(d, sel);
    CHECK(owner[0] == 0);
    CHECK(owner[1] == 1);
    CHECK(owner[2] == 2);
    const Eigen::MatrixXd w = evaluation_influence(d, sel, owner);
    CHECK(w.rows() == d.marker_count());
    CHECK(w.cols() == 3);
    for (Index j = 0; j < w.rows(); ++j) CHECK(w.row(j).sum() == doctest::Approx(1));
    const auto r = evaluate_weights(d, sel, w);
    CHECK(r.per_region.size() == 1);
    CHECK(std::isfinite(r.overall.rmse_mm));
  }

  TEST_CASE("the evaluation plot: deterministic SVG with every method") {
    std::vector<EvalSeries> s = {{"seed", {{6, 1.5, 3.0, 0}, {10, 1.2, 2.5, 0}}}, {"random", {{6, 1.6, 2.9, 0.2}}}};
    const std::string a = eval_svg(s), b = eval_svg(s);
    CHECK(a == b);
    CHECK(a.find("<svg") != std::string::npos);
    CHECK(a.find(">seed</text>") != std::string::npos);
    CHECK(a.find(">random</text>") != std::string::npos);
    CHECK_THROWS_WITH_AS(eval_svg({}), doctest::Contains("[optimark.svg.empty]"), invalid_input);
  }
}
