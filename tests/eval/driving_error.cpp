// eval/driving_error.hpp: the driving models judged by the protocol, against the protocol's own
// reconstructions (linear: evaluate_linear; influence: evaluate_weights), sparse at P = K
// against linear, and the edge error against its definition.
#include <doctest/doctest.h>

#include <optimark/eval/driving_error.hpp>

#include "eval_support.hpp"

namespace driving_error_test {
/// 180 frames of 9 markers, 4 sources (eval_support), every frame, the dense form.
inline EvaluationData data() {
  const Capture c = eval_support::combination_capture(180, 9, 4, 0.2);
  EvaluationProtocol p;
  p.stride = 1;
  p.form = EvaluationForm::dense;
  return prepare_evaluation(c, RegionMap::single(c), p);
}
}  // namespace driving_error_test

TEST_SUITE("eval") {
  TEST_CASE("driving models: linear and influence are the protocol's, sparse at P = K is linear") {
    const EvaluationData d = driving_error_test::data();
    const EvaluationProtocol& p = d.protocol;
    const std::vector<Index> selected = {0, 1, 2, 5};
    const std::vector<Index> owner = assign_by_correlation(d, selected);
    DrivingEvaluation e;
    e.max_markers = 4;
    const std::vector<DrivingReport> r = evaluate_driving_models(d, selected, owner, e);
    REQUIRE(r.size() == 3);
    CHECK(r[0].model == "influence");
    CHECK(r[1].model == "linear");
    CHECK(r[2].model == "sparse");
    const ReconstructionReport lin = evaluate_linear(d, selected);
    const ReconstructionReport inf = evaluate_weights(d, selected, evaluation_influence(d, selected, owner));
    CHECK(r[1].reconstruction.overall.rmse_mm == doctest::Approx(lin.overall.rmse_mm).epsilon(1e-12));
    CHECK(r[1].reconstruction.overall.p95_mm == doctest::Approx(lin.overall.p95_mm).epsilon(1e-12));
    CHECK(r[1].reconstruction.overall.max_mm == doctest::Approx(lin.overall.max_mm).epsilon(1e-12));
    CHECK(r[0].reconstruction.overall.rmse_mm == doctest::Approx(inf.overall.rmse_mm).epsilon(1e-12));
    CHECK(r[0].reconstruction.overall.max_mm == doctest::Approx(inf.overall.max_mm).epsilon(1e-12));
    CHECK(r[2].reconstruction.overall.rmse_mm == doctest::Approx(lin.overall.rmse_mm).epsilon(1e-8));
    CHECK(r[2].edge_rmse_mm == doctest::Approx(r[1].edge_rmse_mm).epsilon(1e-8));
    // The edge error of linear by its definition: per block, the map of the other blocks, every
    // edge vector's squared error.
    const std::vector<Edge> edges = neighbour_edges(d.rest, 6);
    CHECK(r[1].edges == Index(edges.size()));
    double sse = 0;
    for (Index b = 0; b < p.folds; ++b) {
      const Index b0 = d.fold_begin[std::size_t(b)], b1 = d.fold_begin[std::size_t(b + 1)];
      std::vector<Index> train;
      for (Index t = 0; t < d.frame_count(); ++t)
        if (t < b0 || t >= b1) train.push_back(t);
      Eigen::MatrixXd x(Index(train.size()), 12), xt(b1 - b0, 12);
      for (std::size_t k = 0; k < 4; ++k) {
        for (std::size_t i = 0; i < train.size(); ++i)
          x.block<1, 3>(Index(i), 3 * Index(k)) = d.displacement.block<1, 3>(train[i], 3 * selected[k]);
        xt.middleCols<3>(3 * Index(k)) = d.displacement.block(b0, 3 * selected[k], b1 - b0, 3);
      }
      const LinearMap f = fit_linear_map(x, d.displacement(train, Eigen::all), p.ridge);
      const Eigen::MatrixXd est = (xt * f.coefficients).rowwise() + f.intercept;
      for (const Edge& g : edges)
        for (Index t = 0; t < b1 - b0; ++t) {
          const Eigen::RowVector3d de = est.block<1, 3>(t, 3 * g.first) - est.block<1, 3>(t, 3 * g.second);
          const Eigen::RowVector3d dt = d.displacement.block<1, 3>(b0 + t, 3 * g.first) -
                                        d.displacement.block<1, 3>(b0 + t, 3 * g.second);
          sse += (de - dt).squaredNorm();
        }
    }
    CHECK(r[1].edge_rmse_mm == doctest::Approx(std::sqrt(sse / (double(edges.size()) * double(d.frame_count())))));
    // One model alone is that model's report.
    e.max_markers = 3;
    e.models = {"sparse"};
    const std::vector<DrivingReport> three = evaluate_driving_models(d, selected, owner, e);
    REQUIRE(three.size() == 1);
    CHECK(three[0].model == "sparse");
    e.models = {"linear"};
    CHECK(evaluate_driving_models(d, selected, owner, e)[0].reconstruction.overall.rmse_mm ==
          doctest::Approx(lin.overall.rmse_mm).epsilon(1e-12));
    e.models = {"spline"};
    CHECK_THROWS_WITH_AS(evaluate_driving_models(d, selected, owner, e), doctest::Contains("[optimark.evaluate.model]"),
                         invalid_input);
    e.models = {"sparse"};
    e.max_markers = 0;
    CHECK_THROWS_WITH_AS(evaluate_driving_models(d, selected, owner, e),
                         doctest::Contains("[optimark.evaluate.max_markers]"), invalid_input);
  }

  TEST_CASE("driving models nested: each block's own layout; linear and influence are nested_linear's and nested_influence's") {
    const EvaluationData d = driving_error_test::data();
    const EvaluationProtocol& p = d.protocol;
    // A different layout per block (as --nested chooses them), each with its own clusters.
    std::vector<std::vector<Index>> layouts, owners;
    for (Index b = 0; b < p.folds; ++b) {
      layouts.push_back({b % 9, (b + 3) % 9, (b + 5) % 9});
      owners.push_back(assign_by_correlation(d, layouts.back()));
    }
    DrivingEvaluation e;
    e.max_markers = 3;  // = K: sparse is linear
    const std::vector<DrivingReport> r = evaluate_driving_models_nested(d, layouts, owners, e);
    REQUIRE(r.size() == 3);
    const NestedEvaluation lin = nested_linear(d, [&](Index b) { return layouts[std::size_t(b)]; });
    const NestedEvaluation inf = nested_influence(d, [&](Index b) {
      ClusteredLayout l;
      l.selected = layouts[std::size_t(b)];
      l.owner = owners[std::size_t(b)];
      return l;
    });
    CHECK(r[0].reconstruction.overall.rmse_mm == doctest::Approx(inf.rmse).epsilon(1e-12));
    CHECK(r[1].reconstruction.overall.rmse_mm == doctest::Approx(lin.rmse).epsilon(1e-10));
    CHECK(r[2].reconstruction.overall.rmse_mm == doctest::Approx(lin.rmse).epsilon(1e-8));
    // The plain form is the nested one with one layout for every block.
    const std::vector<std::vector<Index>> same(std::size_t(p.folds), layouts[0]), same_owner(std::size_t(p.folds), owners[0]);
    const std::vector<DrivingReport> n = evaluate_driving_models_nested(d, same, same_owner, e);
    const std::vector<DrivingReport> plain = evaluate_driving_models(d, layouts[0], owners[0], e);
    for (std::size_t m = 0; m < 3; ++m) {
      CHECK(n[m].reconstruction.overall.rmse_mm == plain[m].reconstruction.overall.rmse_mm);
      CHECK(n[m].reconstruction.overall.max_mm == plain[m].reconstruction.overall.max_mm);
      CHECK(n[m].edge_rmse_mm == plain[m].edge_rmse_mm);
    }
    // And not with different layouts: the per-block layouts are used.
    CHECK(r[1].reconstruction.overall.rmse_mm != plain[1].reconstruction.overall.rmse_mm);
    layouts.pop_back();
    CHECK_THROWS_WITH_AS(evaluate_driving_models_nested(d, layouts, owners, e),
                         doctest::Contains("[optimark.evaluate.nested_layouts]"), invalid_input);
  }
}
