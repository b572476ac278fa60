// Method steps 1-2: the frames a region uses (every stride-th frame, listwise deletion of
// frames where any of its markers is missing) and its position matrices PX, PY, PZ.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "errors.hpp"
#include "regions.hpp"
#include "types.hpp"

namespace optimark {

/// One region's position matrices over its kept frames.
template <typename Scalar = double>
struct RegionSample {
  std::string region;
  /// Capture marker indices of the region's markers (column j of each matrix = markers[j]).
  std::vector<Index> markers;
  /// Capture frame indices t_0 < t_1 < ... < t_{N-1} that were kept, size N.
  std::vector<Index> frames;
  /// Number of sampled frames (every stride-th) before listwise deletion.
  Index sampled_frames = 0;
  /// axis[a] size = [N, m], mm: column j = marker j's coordinate a (0=x, 1=y, 2=z) at frames.
  std::array<Matrix<Scalar>, 3> axis;

  Index frame_count() const { return Index(frames.size()); }
  Index marker_count() const { return Index(markers.size()); }
};

/// Builds the sample of one region: frames 0, stride, 2*stride, ... of `capture`, minus every
/// frame where any marker of `region` is missing (listwise deletion, method.md step 1).
/// With `listwise = false` (pairwise-complete mode, clean/pairwise.hpp) the sampled frames from the
/// first complete one on are all kept, NaN where a marker is missing; that first complete
/// frame is the rest pose t_0 (error "region.no_complete_frame" when there is none).
/// Throws invalid_input "parameters.stride" for stride < 1 and "region.too_few_frames"
/// when fewer than 2 frames remain.
template <typename Scalar = double>
RegionSample<Scalar> sample_region(const Capture& capture, const ResolvedRegion& region,
                                   Index stride, bool listwise = true) {
  if (stride < 1)
    throw invalid_input("parameters.stride",
                        "stride must be at least 1 (every frame), got " + std::to_string(stride));
  RegionSample<Scalar> s;
  s.region = region.name;
  s.markers = region.markers;
  for (Index t = 0; t < capture.frames(); t += stride) {
    ++s.sampled_frames;
    bool complete = true;
    for (Index m : region.markers) complete = complete && capture.present(t, m);
    if (complete || (!listwise && !s.frames.empty())) s.frames.push_back(t);
  }
  if (!listwise && s.frames.empty())
    throw invalid_input("region.no_complete_frame",
                        "region '" + region.name + "': no sampled frame has all its markers present; "
                        "pairwise-complete correlation still needs one complete frame as the rest pose");
  if (s.frames.size() < 2)
    throw invalid_input("region.too_few_frames",
                        "region '" + region.name + "': " + std::to_string(s.frames.size()) +
                            " usable frame(s) of " + std::to_string(s.sampled_frames) +
                            " sampled (stride " + std::to_string(stride) + ", " +
                            std::to_string(capture.frames()) +
                            " frames in the capture; frames where any of its markers is "
                            "missing are dropped); at least 2 are needed");
  const Index n = s.frame_count(), m = s.marker_count();
  for (int a = 0; a < 3; ++a) {
    s.axis[std::size_t(a)].resize(n, m);
    for (Index j = 0; j < m; ++j)
      for (Index i = 0; i < n; ++i)
        s.axis[std::size_t(a)](i, j) =
            static_cast<Scalar>(capture.positions(s.frames[std::size_t(i)], 3 * s.markers[std::size_t(j)] + a));
  }
  return s;
}

}  // namespace optimark
