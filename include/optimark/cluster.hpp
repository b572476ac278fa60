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
//
// A policy reads the similarity R through the problem, never as a matrix: row(i) (R[i, :]) or
// similarity(i, j). R is either stored (the matrix path) or computed row by row on demand
// (SimilarityRows, e.g. fast/matrix_free.hpp for regions too large for an m x m matrix), and
// the same policy runs on both. A row costs a pass over the region's data on the matrix-free
// path, so a policy should read the rows of the few markers it compares against
// (representatives), as the built-in ones do: they read one row per cluster.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "errors.hpp"
#include "types.hpp"

namespace optimark {

/// Rows of a region's similarity R, for a ClusterProblem whose R is not stored as a matrix.
/// An implementation computes R[i, :] on demand and may keep what it computed
/// (MatrixFreeCorrelation in fast/matrix_free.hpp keeps every row it was asked for).
template <typename Scalar>
class SimilarityRows {
 public:
  /// Row i of R, size = [m]: entry j is R_ij. A view into the provider's memory (or a
  /// matrix's, with a stride), valid as long as the provider.
  using Row = Eigen::Map<const Eigen::Matrix<Scalar, 1, Eigen::Dynamic>, 0, Eigen::InnerStride<>>;

  virtual ~SimilarityRows() = default;
  /// m, the number of markers.
  virtual Index size() const = 0;
  virtual Row row(Index i) const = 0;
  /// R_ij. default = row(i)(j); R is symmetric, so a provider may answer from row j when it
  /// holds row j and not row i (MatrixFreeCorrelation does).
  virtual Scalar similarity(Index i, Index j) const { return row(i)(j); }

 protected:
  SimilarityRows() = default;
  SimilarityRows(const SimilarityRows&) = default;
  SimilarityRows& operator=(const SimilarityRows&) = default;
};

/// What a cluster policy sees of one region. Indices are region-local (0..m-1, the region's
/// marker order).
template <typename Scalar>
class ClusterProblem {
 public:
  using Row = typename SimilarityRows<Scalar>::Row;

  /// R stored: `similarity` size = [m, m]. Throws invalid_input "cluster.size" unless it is
  /// square with one row per displacement.
  ClusterProblem(const Matrix<Scalar>& similarity, const Eigen::VectorXd& displacement, double threshold)
      : displacement(displacement), threshold(threshold), matrix_(&similarity) {
    if (similarity.rows() != similarity.cols() || similarity.rows() != displacement.size())
      throw invalid_input("cluster.size", "ClusterProblem: similarity is " + std::to_string(similarity.rows()) +
                                              "x" + std::to_string(similarity.cols()) + " but displacement has " +
                                              std::to_string(displacement.size()) + " entries");
  }
  /// R computed on demand by `rows` (which must outlive the problem). Throws invalid_input
  /// "cluster.size" unless it has one row per displacement.
  ClusterProblem(const SimilarityRows<Scalar>& rows, const Eigen::VectorXd& displacement, double threshold)
      : displacement(displacement), threshold(threshold), rows_(&rows) {
    if (rows.size() != displacement.size())
      throw invalid_input("cluster.size", "ClusterProblem: " + std::to_string(rows.size()) +
                                              " similarity rows but displacement has " +
                                              std::to_string(displacement.size()) + " entries");
  }

  Index size() const { return displacement.size(); }
  /// R[i, :], size = [m] (a strided view of the matrix on the matrix path).
  Row row(Index i) const {
    if (rows_) return rows_->row(i);
    return Row(matrix_->data() + i, matrix_->cols(), Eigen::InnerStride<>(matrix_->outerStride()));
  }
  /// R_ij: the consolidated correlation (similarity) of markers i and j; R is symmetric.
  Scalar similarity(Index i, Index j) const { return rows_ ? rows_->similarity(i, j) : (*matrix_)(i, j); }

  /// d, size = [m], mm: each marker's largest displacement from the rest frame.
  const Eigen::VectorXd& displacement;
  /// tau = refinement * mean off-diagonal similarity: "similar enough" means R >= tau.
  double threshold;

 private:
  const Matrix<Scalar>* matrix_ = nullptr;      // the matrix path: R stored
  const SimilarityRows<Scalar>* rows_ = nullptr;  // else: rows on demand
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
/// with R[rep, j] >= tau. Reads one row of R per cluster.
///
/// count(p, cap) is the number of clusters operator() forms, found the same way but stopping
/// as soon as the answer is known to exceed `cap`: then it returns cap + 1, having read at
/// most cap rows (the (cap+1)-th cluster is known to exist once cap clusters leave a marker
/// unclustered, before its row is read). A target-count search needs only "how many, or too
/// many" at most factors it tries (layout.hpp), and at a factor slightly too large a real
/// face's greedy would otherwise found thousands of clusters, a row each.
struct GreedyMaxDisplacement {
  static constexpr const char* name = "greedy-max-displacement";

  template <typename Scalar>
  void operator()(const ClusterProblem<Scalar>& p, Clustering& out) const {
    greedy(p, out, p.size());
    out.rebuild_members();
  }

  /// The number of clusters operator() forms, or cap + 1 when it is more than cap (cap >= 0).
  template <typename Scalar>
  Index count(const ClusterProblem<Scalar>& p, Index cap) const {
    Clustering scratch;
    return greedy(p, scratch, cap);
  }

 private:
  /// Forms clusters until every marker is clustered (returns their count) or until `cap`
  /// clusters leave some marker unclustered (returns cap + 1). Leaves members empty.
  template <typename Scalar>
  static Index greedy(const ClusterProblem<Scalar>& p, Clustering& out, Index cap) {
    const Index m = p.size();
    out.clusters.clear();
    out.assignment.assign(std::size_t(m), -1);
    for (Index left = m; left > 0;) {
      if (Index(out.clusters.size()) >= cap) return cap + 1;
      Index rep = -1;
      for (Index j = 0; j < m; ++j)
        if (out.assignment[std::size_t(j)] < 0 && (rep < 0 || p.displacement(j) > p.displacement(rep)))
          rep = j;
      const Index k = Index(out.clusters.size());
      out.clusters.push_back(Cluster{rep, {}});
      const auto row = p.row(rep);
      for (Index j = 0; j < m; ++j)
        if (out.assignment[std::size_t(j)] < 0 && (j == rep || double(row(j)) >= p.threshold)) {
          out.assignment[std::size_t(j)] = k;
          --left;
        }
    }
    return Index(out.clusters.size());
  }
};

/// Step 9. Representatives stay; every other marker joins the cluster whose representative
/// it correlates with most, argmax_k R[rep_k, j] (ties: the earliest cluster). One pass is
/// the fixed point since representatives do not move. Reads each representative's row once
/// (R[rep_k, j], not R[j, rep_k]: the same value, R being symmetric, but on the matrix-free
/// path only the representatives' rows are at hand).
struct Reallocation {
  static constexpr const char* name = "reallocation";
  /// Representatives stay in their clusters, so the count is the one it was given
  /// (count_clusters relies on it).
  static constexpr bool keeps_count = true;

  template <typename Scalar>
  void operator()(const ClusterProblem<Scalar>& p, Clustering& c) const {
    const Index m = p.size();
    if (c.assignment.size() != std::size_t(m) || (m > 0 && c.clusters.empty()))
      throw invalid_input("cluster.reallocation_without_clusters",
                          "Reallocation refines an existing clustering of " + std::to_string(m) +
                              " markers, got one of " + std::to_string(c.assignment.size()) + " markers in " +
                              std::to_string(c.clusters.size()) +
                              " cluster(s); run a policy that builds clusters first");
    std::vector<bool> is_rep(std::size_t(m), false);
    for (const Cluster& k : c.clusters) is_rep[std::size_t(k.representative)] = true;
    // Cluster by cluster, so that each row is read once: best[j] so far and its similarity.
    std::vector<Index> best(std::size_t(m), 0);
    std::vector<Scalar> best_similarity(static_cast<std::size_t>(m));
    for (Index k = 0; k < Index(c.clusters.size()); ++k) {
      const auto row = p.row(c.clusters[std::size_t(k)].representative);
      for (Index j = 0; j < m; ++j)
        if (k == 0 || row(j) > best_similarity[std::size_t(j)]) {
          best[std::size_t(j)] = k;
          best_similarity[std::size_t(j)] = row(j);
        }
    }
    for (Index j = 0; j < m; ++j)
      if (!is_rep[std::size_t(j)]) c.assignment[std::size_t(j)] = best[std::size_t(j)];
    c.rebuild_members();
  }
};

namespace detail {
/// Policy P has count(problem, cap) (GreedyMaxDisplacement does).
template <typename P, typename Scalar, typename = void>
struct has_count : std::false_type {};
template <typename P, typename Scalar>
struct has_count<P, Scalar,
                 std::void_t<decltype(std::declval<const P&>().count(std::declval<const ClusterProblem<Scalar>&>(), Index()))>>
    : std::true_type {};
/// Policy P declares that it never changes the number of clusters (Reallocation does).
template <typename P, typename = void>
struct keeps_count : std::false_type {};
template <typename P>
struct keeps_count<P, std::void_t<decltype(P::keeps_count)>> : std::bool_constant<P::keeps_count> {};
/// Compose<First, Rest...> can count: First counts and every later policy keeps the count.
template <typename Scalar, typename... Policies>
struct composition_counts : std::false_type {};
template <typename Scalar, typename First, typename... Rest>
struct composition_counts<Scalar, First, Rest...>
    : std::bool_constant<has_count<First, Scalar>::value && std::conjunction<keeps_count<Rest>...>::value> {};
}  // namespace detail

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

  /// The number of clusters operator() forms, or cap + 1 when it is more than cap: the first
  /// policy's count, when every later one keeps the count (as in SeedClustering).
  template <typename Scalar, std::enable_if_t<detail::composition_counts<Scalar, Policies...>::value, int> = 0>
  Index count(const ClusterProblem<Scalar>& p, Index cap) const {
    return std::get<0>(policies_).count(p, cap);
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

/// The number of clusters `policy` forms on `p`, or cap + 1 when it is more than cap (cap >= 0):
/// through the policy's count() when it has one (GreedyMaxDisplacement, SeedClustering: at most
/// cap rows read), else by running it.
template <typename Policy, typename Scalar>
Index count_clusters(const Policy& policy, const ClusterProblem<Scalar>& p, Index cap) {
  OPTIMARK_ASSERT(cap >= 0);
  if constexpr (detail::has_count<Policy, Scalar>::value) {
    return policy.count(p, cap);
  } else {
    Clustering c;
    policy(p, c);
    return std::min<Index>(Index(c.clusters.size()), cap + 1);
  }
}

/// Convenience: run a policy on (R, d, tau) and return the clustering. Throws invalid_input
/// "cluster.size" (see ClusterProblem).
template <typename Policy = SeedClustering, typename Scalar>
Clustering cluster_markers(const Matrix<Scalar>& similarity, const Eigen::VectorXd& displacement,
                           double threshold, const Policy& policy = {}) {
  Clustering c;
  policy(ClusterProblem<Scalar>(similarity, displacement, threshold), c);
  return c;
}

}  // namespace optimark
