// eval/*.hpp (protocol ... nested): the protocol where the answer is known, the Gram criterion
// against the frame-by-frame definition, the statistics by hand, nested evaluation by its
// definition, the influence error, the evaluation plot.
#include <doctest/doctest.h>

#include <Eigen/QR>
#include <optimark/select/baselines.hpp>
#include <optimark/svg/eval_svg.hpp>
#include <optimark/eval.hpp>
#include <optimark/select.hpp>
#include <optimark/select/greedy.hpp>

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
