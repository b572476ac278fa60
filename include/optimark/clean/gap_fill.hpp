// Gaps (missing samples), filled: the first of two explicit, reported alternatives to
// method.md's listwise deletion (sample.hpp drops a sampled frame where any marker of the
// region is missing); the other is clean/pairwise.hpp.
//   - fill_gaps(): interpolate interior gaps of at most `max_frames` frames, linearly or with
//     a cubic Hermite curve whose tangents come from the samples around the gap (it falls back
//     to linear where a side has only one sample). Gaps at the start or end of a trajectory
//     are never extrapolated.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"

namespace optimark {

enum class GapFill { linear, cubic };

struct GapFillReport {
  Index max_frames = 0;
  GapFill method = GapFill::linear;
  Index gaps_filled = 0;            // runs of missing frames that were filled
  Index samples_filled = 0;         // marker-frames filled
  Index gaps_left = 0;              // runs left missing (too long, or at an end)
  std::vector<Index> filled_per_marker;  // size = [M]
};

struct GapFillResult {
  Capture capture;
  GapFillReport report;
};

/// Fills interior gaps of at most `max_frames` frames (>= 1) of every marker.
inline GapFillResult fill_gaps(const Capture& capture, Index max_frames, GapFill method = GapFill::linear) {
  if (max_frames < 1)
    throw invalid_input("gaps.max_frames", "gap filling needs a maximum gap length of at least 1 frame, got " +
                                               std::to_string(max_frames));
  GapFillResult out{capture, {}};
  GapFillReport& r = out.report;
  r.max_frames = max_frames;
  r.method = method;
  r.filled_per_marker.assign(std::size_t(capture.markers()), 0);
  const Index T = capture.frames();
  for (Index m = 0; m < capture.markers(); ++m) {
    for (Index f = 0; f < T;) {
      if (capture.present(f, m)) {
        ++f;
        continue;
      }
      Index end = f;  // [f, end) missing
      while (end < T && !capture.present(end, m)) ++end;
      const Index len = end - f;
      if (f == 0 || end == T || len > max_frames) {
        ++r.gaps_left;
        f = end;
        continue;
      }
      const Index a = f - 1, b = end;  // present on both sides
      const Eigen::Vector3d pa = capture.point(a, m), pb = capture.point(b, m);
      const bool cubic = method == GapFill::cubic && a >= 1 && capture.present(a - 1, m) && b + 1 < T &&
                         capture.present(b + 1, m);
      // Tangents per frame (finite differences on each side), scaled to the gap's span.
      const double span = double(b - a);
      const Eigen::Vector3d ta = cubic ? Eigen::Vector3d((pa - capture.point(a - 1, m)) * span) : Eigen::Vector3d::Zero();
      const Eigen::Vector3d tb = cubic ? Eigen::Vector3d((capture.point(b + 1, m) - pb) * span) : Eigen::Vector3d::Zero();
      for (Index g = f; g < end; ++g) {
        const double s = double(g - a) / span;
        Eigen::Vector3d p;
        if (cubic) {
          const double s2 = s * s, s3 = s2 * s;
          p = (2 * s3 - 3 * s2 + 1) * pa + (s3 - 2 * s2 + s) * ta + (-2 * s3 + 3 * s2) * pb + (s3 - s2) * tb;
        } else {
          p = (1 - s) * pa + s * pb;
        }
        out.capture.positions.block<1, 3>(g, 3 * m) = p.transpose();
      }
      ++r.gaps_filled;
      r.samples_filled += len;
      r.filled_per_marker[std::size_t(m)] += len;
      f = end;
    }
  }
  return out;
}

}  // namespace optimark
