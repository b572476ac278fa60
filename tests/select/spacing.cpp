// SelectionConstraints::min_spacing_mm in the conditional-variance optimiser (and so in
// optimized): every chosen pair at least that far apart at rest, in both forms of the data;
// refusals for fixed markers too close and for counts that cannot fit.
#include <doctest/doctest.h>

#include <optimark/compare.hpp>
#include <optimark/eval.hpp>
#include <optimark/select.hpp>
#include <optimark/synth/face.hpp>

#include <limits>
#include <vector>

using namespace optimark;

namespace {
double closest(const EvaluationData& d, const std::vector<Index>& sel) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < sel.size(); ++a)
    for (std::size_t b = 0; b < a; ++b) best = std::min(best, (d.rest.row(sel[a]) - d.rest.row(sel[b])).norm());
  return best;
}
EvaluationData face(EvaluationForm form) {
  static const SynthCapture s = synthesize_face();
  EvaluationProtocol p;
  p.stride = 50;
  p.form = form;
  return prepare_evaluation(s.capture, s.regions, p);
}
}  // namespace

TEST_SUITE("select") {
  TEST_CASE("min spacing: the optimiser keeps it - binds where the unconstrained layout does not - in both forms") {
    for (EvaluationForm form : {EvaluationForm::dense, EvaluationForm::frame_space}) {
      const EvaluationData d = face(form);
      SelectionConstraints c;
      const ConditionalVarianceSelector free_sel(d, c);
      c.min_spacing_mm = 20;
      const ConditionalVarianceSelector spaced(d, c);
      for (Index k : {5, 12}) {
        CAPTURE(k);
        const OptimizedLayout a = free_sel.select(k), b = spaced.select(k);
        CHECK(Index(b.markers.size()) == k);
        CHECK(closest(d, b.markers) >= 20.0);
        if (k == 12) CHECK(closest(d, a.markers) < 20.0);  // the constraint binds
        CHECK(b.objective_mm2 >= a.objective_mm2 * (1 - 1e-9));  // it can only cost
      }
    }
    // The two forms agree under the constraint too.
    SelectionConstraints c;
    c.min_spacing_mm = 20;
    CHECK(ConditionalVarianceSelector(face(EvaluationForm::dense), c).select(12).markers ==
          ConditionalVarianceSelector(face(EvaluationForm::frame_space), c).select(12).markers);
  }

  TEST_CASE("min spacing: fixed markers count - and the refusals") {
    const EvaluationData d = face(EvaluationForm::dense);
    // Marker 0's nearest neighbour.
    Index near = -1;
    double dist = std::numeric_limits<double>::infinity();
    for (Index j = 1; j < d.marker_count(); ++j)
      if ((d.rest.row(0) - d.rest.row(j)).norm() < dist) {
        dist = (d.rest.row(0) - d.rest.row(j)).norm();
        near = j;
      }
    SelectionConstraints c;
    c.fixed = {0, near};
    c.min_spacing_mm = dist * 1.5;
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, c), doctest::Contains("[optimark.select.min_spacing]"),
                         invalid_input);
    // A fixed marker keeps the others away.
    c.fixed = {0};
    const OptimizedLayout l = ConditionalVarianceSelector(d, c).select(8);
    CHECK(l.markers.front() == 0);
    CHECK(closest(d, l.markers) >= dist * 1.5);
    // More markers than fit: 2 markers 1 m apart on a face.
    SelectionConstraints far;
    far.min_spacing_mm = 1000;
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, far).select(2), doctest::Contains("cannot sit"), invalid_input);
    CHECK(ConditionalVarianceSelector(d, far).select(1).markers.size() == 1);  // one marker always fits
    far.min_spacing_mm = -1;
    CHECK_THROWS_WITH_AS(ConditionalVarianceSelector(d, far), doctest::Contains("[optimark.select.min_spacing]"),
                         invalid_input);
    // Other methods cannot honour it: refused, not ignored.
    SelectionConstraints s;
    s.min_spacing_mm = 10;
    CHECK(s.restricts());
    CHECK_THROWS_WITH_AS(check_constraints(*make_method("qr"), s), doctest::Contains("[optimark.select.unsupported]"),
                         invalid_input);
  }
}
