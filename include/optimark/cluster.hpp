// Method steps 8-9: cluster policies and their composition.
//
// A cluster policy is a callable that builds or refines a Clustering of one region:
//
//   struct Policy {
//     static constexpr const char* name;
//     template <typename Scalar>
//     void operator()(const ClusterProblem<Scalar>& problem, Clustering& clustering) const;
//   };
//
// GreedyMaxDisplacement builds clusters from scratch (step 8), Reallocation moves members to
// their best representative (step 9), Compose<A, B, ...> runs policies in order. The seed
// method is SeedClustering = Compose<GreedyMaxDisplacement, Reallocation>.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <tuple>
#include <utility>
#include <vector>

#include "errors.hpp"
#include "sample.hpp"

namespace optimark {

/// What a cluster policy sees of one region. Indices are region-local (0..m-1, the region's
/// marker order).
template <typename Scalar>
struct ClusterProblem {
  /// R, size = [m, m], symmetric: the consolidated correlation (similarity) of the markers.
  const Matrix<Scalar>& similarity;
  /// d, size = [m], mm: each marker's largest displacement from the rest frame.
  const Eigen::VectorXd& displacement;
  /// tau = refinement * mean off-diagonal similarity: "similar enough" means R >= tau.
  double threshold;

  Index size() const { return similarity.rows(); }
};

/// One cluster: its representative and its members (the representative included), both as
/// region-local indices; members in ascending order.
struct Cluster {
  Index representative = -1;
  std::vector<Index> members;
};

/// Clusters in creation order, and each marker's cluster number.
struct Clustering {
  std::vector<Cluster> clusters;
  std::vector<Index> assignment;  // size = [m]: cluster number of each marker, -1 = none

  /// Rebuilds every cluster's member list from `assignment` (ascending marker order).
  void rebuild_members() {
    for (Cluster& c : clusters) c.members.clear();
    for (std::size_t j = 0; j < assignment.size(); ++j)
      if (assignment[j] >= 0) clusters[std::size_t(assignment[j])].members.push_back(Index(j));
  }
};

/// Step 8. Repeat while a marker is unclustered: the unclustered marker with the largest
/// displacement (ties: lowest index) founds a cluster, which takes every unclustered marker j
/// with R[rep, j] >= tau.
struct GreedyMaxDisplacement {
  static constexpr const char* name = "greedy-max-displacement";

  template <typename Scalar>
  void operator()(const ClusterProblem<Scalar>& p, Clustering& out) const {
    const Index m = p.size();
    OPTIMARK_ASSERT(p.displacement.size() == m);
    out.clusters.clear();
    out.assignment.assign(std::size_t(m), -1);
    for (Index left = m; left > 0;) {
      Index rep = -1;
      for (Index j = 0; j < m; ++j)
        if (out.assignment[std::size_t(j)] < 0 && (rep < 0 || p.displacement(j) > p.displacement(rep)))
          rep = j;
      const Index k = Index(out.clusters.size());
      out.clusters.push_back(Cluster{rep, {}});
      for (Index j = 0; j < m; ++j)
        if (out.assignment[std::size_t(j)] < 0 && (j == rep || double(p.similarity(rep, j)) >= p.threshold)) {
          out.assignment[std::size_t(j)] = k;
          --left;
        }
    }
    out.rebuild_members();
  }
};

/// Step 9. Representatives stay; every other marker joins the cluster whose representative
/// it correlates with most, argmax_k R[j, rep_k] (ties: the earliest cluster). One pass is
/// the fixed point since representatives do not move.
struct Reallocation {
  static constexpr const char* name = "reallocation";

  template <typename Scalar>
  void operator()(const ClusterProblem<Scalar>& p, Clustering& c) const {
    const Index m = p.size();
    if (c.assignment.size() != std::size_t(m))
      throw invalid_input("cluster.reallocation_without_clusters",
                          "Reallocation refines an existing clustering of " + std::to_string(m) +
                              " markers, got one of " + std::to_string(c.assignment.size()) +
                              "; run a policy that builds clusters first");
    std::vector<bool> is_rep(std::size_t(m), false);
    for (const Cluster& k : c.clusters) is_rep[std::size_t(k.representative)] = true;
    for (Index j = 0; j < m; ++j) {
      if (is_rep[std::size_t(j)]) continue;
      Index best = 0;
      for (Index k = 1; k < Index(c.clusters.size()); ++k)
        if (p.similarity(j, c.clusters[std::size_t(k)].representative) >
            p.similarity(j, c.clusters[std::size_t(best)].representative))
          best = k;
      c.assignment[std::size_t(j)] = best;
    }
    c.rebuild_members();
  }
};

/// Runs cluster policies in order on the same clustering. Each is stored and reachable
/// through get<I>() (e.g. to read a policy's settings).
template <typename... Policies>
class Compose {
 public:
  static constexpr const char* name = "composed";
  Compose() = default;
  explicit Compose(Policies... policies) : policies_(std::move(policies)...) {}

  template <typename Scalar>
  void operator()(const ClusterProblem<Scalar>& p, Clustering& c) const {
    std::apply([&](const auto&... policy) { (policy(p, c), ...); }, policies_);
  }

  template <std::size_t I>
  const auto& get() const { return std::get<I>(policies_); }
  template <std::size_t I>
  auto& get() { return std::get<I>(policies_); }

 private:
  std::tuple<Policies...> policies_;
};

/// The paper's clustering: greedy by displacement, then reallocation.
using SeedClustering = Compose<GreedyMaxDisplacement, Reallocation>;

/// Convenience: run a policy on (R, d, tau) and return the clustering.
template <typename Policy = SeedClustering, typename Scalar>
Clustering cluster_markers(const Matrix<Scalar>& similarity, const Eigen::VectorXd& displacement,
                           double threshold, const Policy& policy = {}) {
  if (similarity.rows() != similarity.cols() || similarity.rows() != displacement.size())
    throw invalid_input("cluster.size", "cluster_markers: similarity is " +
                                            std::to_string(similarity.rows()) + "x" +
                                            std::to_string(similarity.cols()) +
                                            " but displacement has " +
                                            std::to_string(displacement.size()) + " entries");
  Clustering c;
  policy(ClusterProblem<Scalar>{similarity, displacement, threshold}, c);
  return c;
}

}  // namespace optimark
