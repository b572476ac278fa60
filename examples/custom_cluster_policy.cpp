// A cluster policy written outside the library: after the paper's greedy clustering and
// reallocation, merge every singleton cluster into the cluster whose representative it
// correlates with most (studios rarely want a marker that stands for nothing but itself).
// It composes with the library's policies through optimark::Compose.
#include <optimark/optimark.hpp>
#include <optimark/synth/face.hpp>

#include <cstdio>

struct MergeSingletons {
  static constexpr const char* name = "merge-singletons";
  template <typename Scalar>
  void operator()(const optimark::ClusterProblem<Scalar>& p, optimark::Clustering& c) const {
    for (std::size_t k = c.clusters.size(); k-- > 0;) {
      if (c.clusters.size() < 2 || c.clusters[k].members.size() != 1) continue;
      const optimark::Index lone = c.clusters[k].representative;
      std::size_t best = (k == 0) ? 1 : 0;
      for (std::size_t q = 0; q < c.clusters.size(); ++q)
        if (q != k && p.similarity(lone, c.clusters[q].representative) > p.similarity(lone, c.clusters[best].representative))
          best = q;
      c.clusters.erase(c.clusters.begin() + std::ptrdiff_t(k));
      for (auto& a : c.assignment)
        if (a > optimark::Index(k)) --a;
      c.assignment[std::size_t(lone)] = optimark::Index(best > k ? best - 1 : best);
      c.rebuild_members();
    }
  }
};

int main() {
  const optimark::SynthCapture dense = optimark::synthesize_face();
  using Policy = optimark::Compose<optimark::GreedyMaxDisplacement, optimark::Reallocation, MergeSingletons>;
  optimark::LayoutParameters params;
  params.refinement = 1.3;
  const auto seed = optimark::compute_layout(dense.capture, dense.regions, params);
  const auto merged = optimark::LayoutOptimizer<double, optimark::PearsonSum, Policy>(params).run(dense.capture, dense.regions);
  std::size_t singletons = 0;
  for (const auto& r : merged.regions)
    for (const auto& c : r.clustering.clusters) singletons += (c.members.size() == 1 && r.markers.size() > 1) ? 1 : 0;
  std::printf("seed method: %zu markers; with MergeSingletons: %zu markers, %zu singleton clusters left\n",
              seed.layout.size(), merged.layout.size(), singletons);
  return singletons == 0 && merged.layout.size() <= seed.layout.size() ? 0 : 1;
}
