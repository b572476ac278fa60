// Gaps (missing samples): filling short gaps, and pairwise-complete correlation.
//
// method.md's default is listwise deletion (sample.hpp): a sampled frame where any marker of
// the region is missing is dropped. Two alternatives, both explicit and reported:
//   - fill_gaps(): interpolate interior gaps of at most `max_frames` frames, linearly or with
//     a cubic Hermite curve whose tangents come from the samples around the gap (it falls back
//     to linear where a side has only one sample). Gaps at the start or end of a trajectory
//     are never extrapolated.
//   - pearson_pairwise_complete(): each pair's correlation over the frames where both are
//     present (pandas' and R's "pairwise.complete.obs"), centred on that pair's own means.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "errors.hpp"
#include "sample.hpp"
#include "types.hpp"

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

/// Pearson correlation of the columns of X (size = [N, m], NaN = missing), each pair over the
/// rows where both are present, centred on that pair's means. A pair with fewer than 2 common
/// rows, or constant over them, correlates 0 (the zero-variance rule); the diagonal is 1;
/// results are clamped to [-1, 1]. O(N m^2), accumulated in double.
template <typename Derived>
Matrix<typename Derived::Scalar> pearson_pairwise_complete(const Eigen::MatrixBase<Derived>& X,
                                                           Index* min_common_rows = nullptr) {
  using Scalar = typename Derived::Scalar;
  const Index n = X.rows(), m = X.cols();
  Matrix<Scalar> R = Matrix<Scalar>::Identity(m, m);
  Index fewest = n;
  for (Index i = 0; i < m; ++i)
    for (Index j = i + 1; j < m; ++j) {
      double si = 0, sj = 0;
      Index k = 0;
      bool vary_i = false, vary_j = false;  // exact zero-variance test, as in pearson()
      double first_i = 0, first_j = 0;
      for (Index t = 0; t < n; ++t)
        if (std::isfinite(double(X(t, i))) && std::isfinite(double(X(t, j)))) {
          if (k == 0) {
            first_i = double(X(t, i));
            first_j = double(X(t, j));
          }
          vary_i = vary_i || double(X(t, i)) != first_i;
          vary_j = vary_j || double(X(t, j)) != first_j;
          si += double(X(t, i));
          sj += double(X(t, j));
          ++k;
        }
      fewest = std::min(fewest, k);
      double r = 0;
      if (k >= 2 && vary_i && vary_j) {
        const double mi = si / double(k), mj = sj / double(k);
        double cij = 0, cii = 0, cjj = 0;
        for (Index t = 0; t < n; ++t)
          if (std::isfinite(double(X(t, i))) && std::isfinite(double(X(t, j)))) {
            const double di = double(X(t, i)) - mi, dj = double(X(t, j)) - mj;
            cij += di * dj;
            cii += di * di;
            cjj += dj * dj;
          }
        if (cii > 0 && cjj > 0) r = std::clamp(cij / std::sqrt(cii * cjj), -1.0, 1.0);
      }
      R(i, j) = R(j, i) = Scalar(r);
    }
  if (min_common_rows) *min_common_rows = m > 1 ? fewest : n;
  return R;
}

}  // namespace optimark
