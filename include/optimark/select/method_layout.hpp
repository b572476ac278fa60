// A layout chosen by any method of the seam (select/method.hpp) as a LayoutResult, the seed
// method's own type, so that everything downstream of a layout (the report, the picture,
// mirroring, influence weights, driving a mesh) works on it exactly as on the seed's.
//
// The clusters are per region, as the seed method's are (docs/method.md step 9): each marker
// joins the layout marker of its own region it correlates with most (PearsonSum over the kept
// frames of the evaluation data, ties: the earlier layout marker); a layout marker is its own
// cluster's representative. So a region must hold at least one layout marker; a method that
// leaves one empty is refused (invalid_input "layout.empty_region"; `optimized` and `variance`
// keep one marker per region by default when K allows). Per region the report's
// mean_correlation is the mean off-diagonal PearsonSum of its markers and its threshold 0 (no
// threshold chose this layout); the displacement is each marker's largest over the kept
// frames. The layout markers' order: region by region, in the order the method chose them.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../layout.hpp"
#include "../regions.hpp"
#include "../types.hpp"
#include "../eval/nested.hpp"
#include "../eval/protocol.hpp"

namespace optimark {

/// `chosen` (indices into d.markers), with `d` prepared from `capture` and `regions`
/// (prepare_evaluation), as a LayoutResult (see the top). `requested` = the K asked for.
inline LayoutResult method_layout(const Capture& capture, const RegionMap& regions, const EvaluationData& d,
                                  const ClusteredLayout& chosen, Index requested) {
  const ResolvedRegions resolved = resolve_regions(capture, regions);
  if (resolved.regions.size() != d.regions.size())
    throw invalid_input("layout.foreign_data", "the evaluation data has " + std::to_string(d.regions.size()) +
                                                   " regions, the region map " +
                                                   std::to_string(resolved.regions.size()));
  LayoutResult result;
  result.parameters.stride = d.protocol.stride;
  result.parameters.target_count = requested;
  result.metric = PearsonSum::name;
  result.refinement = 0;
  result.target.requested = requested;
  result.target.achieved = Index(chosen.selected.size());
  result.target.exact = result.target.achieved == requested;
  result.excluded = resolved.excluded;
  const Index stride = d.protocol.stride;
  const Index sampled = (capture.frames() + stride - 1) / stride;
  Index offset = 0;  // d's markers are the regions' markers, region by region
  for (std::size_t g = 0; g < resolved.regions.size(); ++g) {
    const ResolvedRegion& r = resolved.regions[g];
    const Index m = Index(r.markers.size());
    std::vector<Index> reps;  // region-local, in the method's order
    for (Index j : chosen.selected)
      if (j >= offset && j < offset + m) reps.push_back(j - offset);
    if (reps.empty())
      throw invalid_input("layout.empty_region", "the layout has no marker in region '" + r.name +
                                                     "', so its markers have no cluster; ask for more markers, or "
                                                     "a method that keeps one per region (optimized, variance)");
    Eigen::VectorXd displacement(m);
    std::vector<Index> members(static_cast<std::size_t>(m));
    for (Index j = 0; j < m; ++j) {
      double largest = 0;
      for (Index t = 0; t < d.frame_count(); ++t)
        largest = std::max(largest, d.displacement.block<1, 3>(t, 3 * (offset + j)).norm());
      displacement(j) = largest;
      members[std::size_t(j)] = offset + j;
    }
    const double mu = mean_similarity(d, members);
    std::vector<Index> rep_markers;
    for (Index rep : reps) rep_markers.push_back(offset + rep);
    const Eigen::MatrixXd rep_r = similarity_columns(d, rep_markers);  // [M, reps]
    RegionLayout region = detail::region_layout(capture, r.name, r.markers, sampled, d.frames, mu, 0.0, displacement);
    region.clustering.assignment.assign(std::size_t(m), -1);
    for (Index rep : reps) {
      region.clustering.assignment[std::size_t(rep)] = Index(region.clustering.clusters.size());
      region.clustering.clusters.push_back(Cluster{rep, {}});
    }
    for (Index j = 0; j < m; ++j) {
      if (region.clustering.assignment[std::size_t(j)] >= 0) continue;
      Index best = 0;
      for (Index k = 1; k < Index(reps.size()); ++k)
        if (rep_r(offset + j, k) > rep_r(offset + j, best))
          best = k;
      region.clustering.assignment[std::size_t(j)] = best;
    }
    region.clustering.rebuild_members();
    detail::add_region(capture, std::move(region), result);
    offset += m;
  }
  return result;
}

}  // namespace optimark
