// A layout method written outside the library, run through the method seam
// (optimark/select/method.hpp) exactly as the built-in ones: evaluated plain and nested by
// MethodComparison, and offered to the recommendation (InnerCvSelection) as one more candidate.
//
// The method: farthest-point sampling in motion space. Start from the marker that moves most;
// then repeatedly take the marker whose displacement trajectory is farthest (RMS over the
// training frames) from every marker taken so far. It spreads the layout over distinct motions
// rather than over the face's surface (the built-in "farthest" looks at the rest pose only).
#include <optimark/compare/comparison.hpp>
#include <optimark/select/registry.hpp>
#include <optimark/synth/face.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

class MotionFarthest : public optimark::LayoutMethod {
 public:
  std::string name() const override { return "motion-farthest"; }

  optimark::ClusteredLayout choose(const optimark::EvaluationData& training, optimark::Index k,
                                   const optimark::SelectionConstraints&) const override {
    using optimark::Index;
    const Index m = training.marker_count();
    const auto& x = training.displacement;  // [N, 3M], mm
    // Trajectory distance between markers i and j: RMS over frames of |d_i(t) - d_j(t)|.
    const auto distance = [&](Index i, Index j) {
      return (x.middleCols(3 * i, 3) - x.middleCols(3 * j, 3)).norm() / std::sqrt(double(x.rows()));
    };
    std::vector<Index> chosen;
    Index first = 0;
    for (Index j = 1; j < m; ++j)
      if (x.middleCols(3 * j, 3).norm() > x.middleCols(3 * first, 3).norm()) first = j;
    chosen.push_back(first);
    std::vector<double> nearest(std::size_t(m), std::numeric_limits<double>::infinity());
    while (Index(chosen.size()) < k) {
      for (Index j = 0; j < m; ++j) nearest[std::size_t(j)] = std::min(nearest[std::size_t(j)], distance(j, chosen.back()));
      Index best = -1;
      for (Index j = 0; j < m; ++j)
        if (std::find(chosen.begin(), chosen.end(), j) == chosen.end() &&
            (best < 0 || nearest[std::size_t(j)] > nearest[std::size_t(best)]))
          best = j;
      chosen.push_back(best);
    }
    return optimark::with_clusters(training, chosen);  // each marker to its most correlated layout marker
  }
};

int main() {
  const optimark::SynthCapture face = optimark::synthesize_face();
  optimark::EvaluationProtocol protocol;
  protocol.stride = 20;  // every 20th frame: enough for an example, quick under the sanitizers
  const optimark::EvaluationData data = optimark::prepare_evaluation(face.capture, face.regions, protocol);
  const optimark::MethodComparison comparison(data, /*nested=*/true);
  const std::vector<optimark::Index> counts = {6, 10};

  const MotionFarthest mine;
  std::vector<std::shared_ptr<const optimark::LayoutMethod>> candidates = optimark::default_candidates();
  candidates.push_back(std::make_shared<MotionFarthest>());
  const optimark::InnerCvSelection extended(candidates, "optimized+mine");

  std::printf("nested linear RMSE on the synthetic face (%lld markers, %lld frames):\n",
              static_cast<long long>(data.marker_count()), static_cast<long long>(data.frame_count()));
  int failures = 0;
  const auto qr = optimark::make_method("qr");
  const std::vector<const optimark::LayoutMethod*> methods = {&mine, qr.get(), &extended};
  for (const optimark::LayoutMethod* method : methods) {
    for (const optimark::MethodRow& row : comparison.run(*method, counts)) {
      std::printf("  %-16s K = %2lld: %.3f mm%s%s\n", row.method.c_str(), static_cast<long long>(row.requested),
                  row.nested_rmse, row.layout.note.empty() ? "" : "  -- ", row.layout.note.c_str());
      failures += !(row.nested_rmse > 0) || optimark::Index(row.layout.selected.size()) != row.requested;
    }
  }
  return failures == 0 ? 0 : 1;
}
