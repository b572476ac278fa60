// Points within a radius of a query, for the influence weights of dense captures: a k-d tree
// (nanoflann, Debian libnanoflann-dev, header-only) when <nanoflann.hpp> is on the include path,
// else every point. The tree only proposes candidates: the radius is widened by a relative 1e-9
// against the tree's own rounding of squared distances, and callers recompute every distance
// with their own arithmetic, so a result is the brute-force one, ties included (as
// clean/stabilize.hpp's neighbour search).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "../types.hpp"

#if !defined(OPTIMARK_NO_NANOFLANN) && __has_include(<nanoflann.hpp>)
#include <nanoflann.hpp>
#define OPTIMARK_RIG_HAS_NANOFLANN 1
#else
#define OPTIMARK_RIG_HAS_NANOFLANN 0
#endif

namespace optimark {

/// The rows of a [P, 3] matrix (mm), indexed for radius queries. `points` must outlive it.
class PointIndex {
 public:
  explicit PointIndex(const Eigen::MatrixXd& points) : points_(points) {
#if OPTIMARK_RIG_HAS_NANOFLANN
    if (points.rows() > 0) {
      cloud_ = std::make_unique<Cloud>(Cloud{&points_});
      tree_ = std::make_unique<Tree>(3, *cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    }
#endif
  }

  /// Whether a k-d tree serves the queries (false: every point is a candidate).
  static constexpr bool has_tree() { return OPTIMARK_RIG_HAS_NANOFLANN != 0; }

  /// The indices (ascending) of every point within `radius` of `query`, and perhaps a few just
  /// beyond it (within radius (1 + 1e-9)): candidates for the caller's own distance test.
  std::vector<Index> candidates(const Eigen::Vector3d& query, double radius) const {
    std::vector<Index> out;
#if OPTIMARK_RIG_HAS_NANOFLANN
    if (tree_) {
      const double q[3] = {query(0), query(1), query(2)};
      std::vector<std::pair<std::size_t, double>> within;
      tree_->radiusSearch(q, radius * radius * (1 + 1e-9) + 1e-300, within, nanoflann::SearchParams(32, 0, false));
      for (const auto& w : within) out.push_back(Index(w.first));
      std::sort(out.begin(), out.end());
      return out;
    }
#endif
    for (Index i = 0; i < points_.rows(); ++i) out.push_back(i);
    (void)query;
    (void)radius;
    return out;
  }

  /// A radius within which point i has at least one other point (the distance to its tree
  /// nearest other point, or infinity for a single point), for nearest-neighbour queries.
  double nearest_other_bound(Index i) const {
#if OPTIMARK_RIG_HAS_NANOFLANN
    if (tree_ && points_.rows() >= 2) {
      const double q[3] = {points_(i, 0), points_(i, 1), points_(i, 2)};
      std::size_t idx[2];
      double d2[2];
      const std::size_t found = tree_->knnSearch(q, 2, idx, d2);
      // The two nearest hold i itself (or a point at its place): the second is another point's.
      return std::sqrt(d2[found - 1]);
    }
#endif
    (void)i;
    return std::numeric_limits<double>::infinity();
  }

 private:
  const Eigen::MatrixXd& points_;
#if OPTIMARK_RIG_HAS_NANOFLANN
  struct Cloud {
    const Eigen::MatrixXd* p;
    std::size_t kdtree_get_point_count() const { return std::size_t(p->rows()); }
    double kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*p)(Index(i), Index(dim)); }
    template <class Box>
    bool kdtree_get_bbox(Box&) const { return false; }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::size_t>;
  std::unique_ptr<Cloud> cloud_;
  std::unique_ptr<Tree> tree_;
#endif
};

}  // namespace optimark
