// Edge error: how a driven surface tears. Two neighbouring vertices driven by different marker
// sets can each be close to the truth and still move apart; the error of the edge vector
// between them shows it where the vertex error does not.
//
//   edge_rmse = sqrt( mean over frames t and edges (i, j) of |(u^_i - u^_j) - (u_i - u_j)|^2 )
//
// with u the true and u^ the reconstructed displacements (mm; the rest edge cancels). Edges are
// a mesh's (every side of every face, each once), or, where no mesh is given, each vertex's k
// nearest neighbours at rest (rig/neighbours.hpp's search; each pair once).
//
// Data layout: edges are pairs (i, j), i < j, ascending; displacements size = [T, 3V], mm,
// column 3v + b.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "mesh.hpp"
#include "neighbours.hpp"

namespace optimark {

using Edge = std::pair<Index, Index>;

/// Every side of every face of `mesh`, each once as (i, j) with i < j, ascending.
inline std::vector<Edge> mesh_edges(const Mesh& mesh) {
  validate_mesh(mesh);
  std::vector<Edge> e;
  for (const MeshFace& f : mesh.faces)
    for (std::size_t c = 0; c < f.vertex.size(); ++c) {
      const Index a = f.vertex[c], b = f.vertex[(c + 1) % f.vertex.size()];
      if (a != b) e.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

/// Each point's `k` nearest other points (size = [V, 3], mm; ties: the lower index), as
/// pairs (i, j), i < j, each once, ascending. The k-d tree proposes candidates within a growing
/// radius; the distances and the choice are this function's own, so the result is the brute
/// force one.
inline std::vector<Edge> neighbour_edges(const Eigen::MatrixXd& points, Index k) {
  if (points.cols() != 3) throw invalid_input("edges.points", "points must be [V, 3], got " + std::to_string(points.cols()) + " columns");
  if (k < 1) throw invalid_input("edges.k", "k must be at least 1, got " + std::to_string(k));
  const Index v = points.rows();
  std::vector<Edge> e;
  if (v < 2) return e;
  const Index want = std::min(k, v - 1);
  const PointIndex index(points);
  // A starting radius from the point cloud's extent: about `want` points per ball for an even
  // spread over a surface, doubled until enough are found.
  const double extent = (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm();
  const double start = extent > 0 ? extent * std::sqrt(double(want + 1) / double(v)) : 1.0;
  std::vector<std::pair<double, Index>> near;
  for (Index i = 0; i < v; ++i) {
    double r = start;
    for (;;) {
      near.clear();
      for (Index j : index.candidates(points.row(i).transpose(), r))
        if (j != i) {
          const double d = (points.row(i) - points.row(j)).norm();
          if (d <= r || !PointIndex::has_tree()) near.emplace_back(d, j);  // no tree: every point
        }
      if (Index(near.size()) >= want || !PointIndex::has_tree()) break;
      r *= 2;
    }
    std::partial_sort(near.begin(), near.begin() + std::min<std::ptrdiff_t>(std::ptrdiff_t(want), std::ptrdiff_t(near.size())),
                      near.end());
    for (Index n = 0; n < want && n < Index(near.size()); ++n) {
      const Index j = near[std::size_t(n)].second;
      e.emplace_back(std::min(i, j), std::max(i, j));
    }
  }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

/// Sum over rows and `edges` of |(est_i - est_j) - (truth_i - truth_j)|^2 (mm^2), both size =
/// [T, 3V]: the numerator of edge_rmse, for sums over blocks.
template <typename DA, typename DB>
double edge_squared_error(const Eigen::MatrixBase<DA>& truth, const Eigen::MatrixBase<DB>& estimate,
                          const std::vector<Edge>& edges) {
  if (truth.rows() != estimate.rows() || truth.cols() != estimate.cols())
    throw invalid_input("edges.size", "truth is [" + std::to_string(truth.rows()) + ", " + std::to_string(truth.cols()) +
                                          "], the estimate [" + std::to_string(estimate.rows()) + ", " +
                                          std::to_string(estimate.cols()) + "]");
  double sum = 0;
  for (const Edge& e : edges) {
    if (e.first < 0 || e.second < 0 || 3 * std::max(e.first, e.second) + 2 >= truth.cols())
      throw invalid_input("edges.index", "edge (" + std::to_string(e.first) + ", " + std::to_string(e.second) +
                                             ") outside the " + std::to_string(truth.cols() / 3) + " vertices");
    for (Index b = 0; b < 3; ++b)
      sum += ((estimate.col(3 * e.first + b) - estimate.col(3 * e.second + b)) -
              (truth.col(3 * e.first + b) - truth.col(3 * e.second + b)))
                 .squaredNorm();
  }
  return sum;
}

/// The edge RMSE at the top of this header (NaN when there is no edge or no row).
template <typename DA, typename DB>
double edge_rmse(const Eigen::MatrixBase<DA>& truth, const Eigen::MatrixBase<DB>& estimate, const std::vector<Edge>& edges) {
  const double sum = edge_squared_error(truth, estimate, edges);
  const double n = double(edges.size()) * double(truth.rows());
  return n > 0 ? std::sqrt(sum / n) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace optimark
