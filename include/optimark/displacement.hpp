// Method step 7: each marker's displacement, the largest 3D distance from its position in the
// first kept frame t_0 (the rest pose).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "sample.hpp"

namespace optimark {

/// d_j = max over kept frames t of |p_j(t) - p_j(t_0)| (mm), size = [m]. Computed in double.
/// Frames where marker j is missing (NaN, pairwise-complete mode only) are skipped.
template <typename Scalar>
Eigen::VectorXd max_displacement(const RegionSample<Scalar>& sample) {
  const Index n = sample.frame_count(), m = sample.marker_count();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(m);
  for (Index j = 0; j < m; ++j)
    for (Index t = 1; t < n; ++t) {
      double s = 0;
      for (std::size_t a = 0; a < 3; ++a) {
        const double delta = double(sample.axis[a](t, j)) - double(sample.axis[a](0, j));
        s += delta * delta;
      }
      if (std::isfinite(s)) d(j) = std::max(d(j), std::sqrt(s));
    }
  return d;
}

}  // namespace optimark
