// Each marker's held-out error (eval/marker_error.hpp): marker_error_pooled over the markers it is the
// evaluation's RMSE, one layout (evaluate_linear) or a layout per block (nested_linear), and
// the dense form's per-marker errors equal frame space's kernel form.
#include <doctest/doctest.h>

#include <optimark/eval.hpp>

#include <cmath>
#include <vector>

#include "eval/eval_support.hpp"

using namespace optimark;

namespace {
EvaluationData marker_error_prepared(const Capture& c, EvaluationForm form) {
  EvaluationProtocol p;
  p.stride = 1;
  p.form = form;
  RegionMap map;
  map.regions.push_back(Region{"all", c.marker_names});
  return prepare_evaluation(c, map, p);
}
double marker_error_pooled(const Eigen::VectorXd& per_marker) { return std::sqrt(per_marker.squaredNorm() / double(per_marker.size())); }
}  // namespace

TEST_SUITE("eval") {
  TEST_CASE("marker error: pooled over the markers it is the linear report's RMSE - both forms agree marker by marker") {
    const Capture c = eval_support::combination_capture(90, 20, 5, 0.3);
    const EvaluationData dense = marker_error_prepared(c, EvaluationForm::dense);
    const EvaluationData frame = marker_error_prepared(c, EvaluationForm::frame_space);
    REQUIRE(frame.frame_space);
    REQUIRE_FALSE(dense.frame_space);
    for (const std::vector<Index>& sel : {std::vector<Index>{0}, {4, 1}, {0, 1, 2, 9, 14}}) {
      const auto same = [&](Index) { return sel; };
      const Eigen::VectorXd ed = marker_rmse(dense, same), ef = marker_rmse(frame, same);
      REQUIRE(ed.size() == dense.marker_count());
      CHECK(marker_error_pooled(ed) == doctest::Approx(evaluate_linear(dense, sel).overall.rmse_mm).epsilon(1e-9));
      CHECK(marker_error_pooled(ef) == doctest::Approx(evaluate_linear(frame, sel).overall.rmse_mm).epsilon(1e-9));
      for (Index j = 0; j < ed.size(); ++j) CHECK(ef(j) == doctest::Approx(ed(j)).epsilon(1e-7).scale(1e-6));
      CHECK(ed.minCoeff() >= 0);
      CHECK(ed.maxCoeff() > 0);
    }
  }

  TEST_CASE("marker error: a layout per block gives the nested RMSE") {
    const Capture c = eval_support::combination_capture(90, 20, 7, 0.3);
    for (EvaluationForm form : {EvaluationForm::dense, EvaluationForm::frame_space}) {
      const EvaluationData d = marker_error_prepared(c, form);
      const std::vector<std::vector<Index>> per_block = {{0, 3}, {1, 2}, {5, 7}, {0, 9}, {4, 6}};
      const auto of = [&](Index b) { return per_block[std::size_t(b)]; };
      CHECK(marker_error_pooled(marker_rmse(d, of)) == doctest::Approx(nested_linear(d, of).rmse).epsilon(1e-9));
    }
  }

  TEST_CASE("marker error: a marker of the layout is reconstructed from itself almost exactly") {
    // The map's input includes the marker's own displacement: only the tiny relative ridge
    // (1e-6) stands between its estimate and the truth.
    const Capture c = eval_support::combination_capture(90, 20, 3, 0.3);
    const EvaluationData d = marker_error_prepared(c, EvaluationForm::dense);
    const std::vector<Index> sel = {2, 11};
    const Eigen::VectorXd e = marker_rmse(d, [&](Index) { return sel; });
    CHECK(e(2) < 1e-3 * e.maxCoeff());
    CHECK(e(11) < 1e-3 * e.maxCoeff());
  }

  TEST_CASE("marker error: a bad layout is refused with its id") {
    const Capture c = eval_support::combination_capture(60, 5, 3, 0.3);
    const EvaluationData d = marker_error_prepared(c, EvaluationForm::dense);
    CHECK_THROWS_WITH(marker_rmse(d, [](Index) { return std::vector<Index>{}; }), doctest::Contains("evaluate.empty_layout"));
    CHECK_THROWS_WITH(marker_rmse(d, [](Index) { return std::vector<Index>{999}; }), doctest::Contains("evaluate.marker"));
  }
}
