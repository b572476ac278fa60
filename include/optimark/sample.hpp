// Method steps 1-2: the frames a region uses (every stride-th frame, listwise deletion of
// frames where any of its markers is missing) and its position matrices PX, PY, PZ.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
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

/// The one stride check: every stride-th frame needs stride >= 1. Throws invalid_input
/// "parameters.stride" (the layout, its matrix-free path, drive and evaluate all use it).
inline void require_stride(Index stride) {
  if (stride < 1)
    throw invalid_input("parameters.stride",
                        "stride must be at least 1 (every frame), got " + std::to_string(stride));
}

/// The frames one region uses (method.md steps 1-2).
struct FrameSelection {
  std::vector<Index> frames;  // capture frames kept, ascending (t_0 first)
  Index sampled = 0;          // every stride-th frame, before listwise deletion
};

/// Frames 0, stride, 2*stride, ... of `capture`, minus every frame where any marker of `region`
/// is missing (listwise deletion, method.md step 1). With `listwise = false` (pairwise-complete
/// mode, clean/pairwise.hpp) the sampled frames from the first complete one on are all kept;
/// that first complete frame is the rest pose t_0 (error "region.no_complete_frame" when there
/// is none). Throws invalid_input "parameters.stride" for stride < 1 and
/// "region.too_few_frames" when fewer than 2 frames remain.
inline FrameSelection select_frames(const Capture& capture, const ResolvedRegion& region, Index stride,
                                    bool listwise = true) {
  require_stride(stride);
  // Completeness scanned column by column: the capture is column-major, and a matrix-free
  // region has thousands of markers.
  std::vector<unsigned char> complete(std::size_t(capture.frames()), 1);
  for (Index m : region.markers)
    for (Index a = 0; a < 3; ++a) {
      const double* x = capture.positions.data() + (3 * m + a) * capture.frames();
      for (Index t = 0; t < capture.frames(); t += stride)
        if (!std::isfinite(x[t])) complete[std::size_t(t)] = 0;
    }
  FrameSelection s;
  for (Index t = 0; t < capture.frames(); t += stride) {
    ++s.sampled;
    if (complete[std::size_t(t)] || (!listwise && !s.frames.empty())) s.frames.push_back(t);
  }
  if (!listwise && s.frames.empty())
    throw invalid_input("region.no_complete_frame",
                        "region '" + region.name + "': no sampled frame has all its markers present; "
                        "pairwise-complete correlation still needs one complete frame as the rest pose");
  if (s.frames.size() < 2)
    throw invalid_input("region.too_few_frames",
                        "region '" + region.name + "': " + std::to_string(s.frames.size()) +
                            " usable frame(s) of " + std::to_string(s.sampled) +
                            " sampled (stride " + std::to_string(stride) + ", " +
                            std::to_string(capture.frames()) +
                            " frames in the capture; frames where any of its markers is "
                            "missing are dropped); at least 2 are needed");
  return s;
}

/// Builds the sample of one region over the frames select_frames keeps (same arguments, same
/// errors), positions rounded to Scalar.
template <typename Scalar = double>
RegionSample<Scalar> sample_region(const Capture& capture, const ResolvedRegion& region,
                                   Index stride, bool listwise = true) {
  FrameSelection selected = select_frames(capture, region, stride, listwise);
  RegionSample<Scalar> s;
  s.region = region.name;
  s.markers = region.markers;
  s.frames = std::move(selected.frames);
  s.sampled_frames = selected.sampled;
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
