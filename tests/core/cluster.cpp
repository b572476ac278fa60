// Tests of cluster.hpp: greedy clustering, reallocation and composition on similarity
// matrices whose answers are worked out in the comments; the same policies through a row
// provider written here (ClusterProblem over SimilarityRows), and which rows they read.
#include <optimark/cluster.hpp>

#include <doctest/doctest.h>

using optimark::Index;

namespace {
optimark::Matrix<double> sym(std::initializer_list<std::initializer_list<double>> rows) {
  optimark::Matrix<double> R(Index(rows.size()), Index(rows.size()));
  Index i = 0;
  for (const auto& row : rows) {
    Index j = 0;
    for (double v : row) R(i, j++) = v;
    ++i;
  }
  return R;
}
std::vector<Index> v(std::initializer_list<Index> x) { return x; }

/// A row provider over a stored matrix that records which rows are asked for.
class RecordingRows final : public optimark::SimilarityRows<double> {
 public:
  explicit RecordingRows(const optimark::Matrix<double>& R) : R_(R) {}
  Index size() const override { return R_.rows(); }
  Row row(Index i) const override {
    asked.push_back(i);
    return Row(R_.data() + i, R_.cols(), Eigen::InnerStride<>(R_.outerStride()));
  }
  mutable std::vector<Index> asked;

 private:
  const optimark::Matrix<double>& R_;
};
}  // namespace

TEST_SUITE("cluster") {
  // Four markers, displacements 4 > 3 > 2 > 1 so representatives are tried in index order.
  //   R01 = .5, R02 = .9, R03 = .6, R12 = 1.0, R13 = .2, R23 = .1; tau = .55.
  // Greedy: rep 0 takes 2 (.9 >= .55) and 3 (.6 >= .55), not 1 (.5): {0,2,3}; then rep 1: {1}.
  // Reallocation: marker 2 correlates more with rep 1 (1.0) than with rep 0 (.9): moves;
  // marker 3: .6 with rep 0 vs .2 with rep 1: stays. Result {0,3}, {1,2}.
  const auto R = sym({{3, .5, .9, .6}, {.5, 3, 1.0, .2}, {.9, 1.0, 3, .1}, {.6, .2, .1, 3}});
  const Eigen::VectorXd d = (Eigen::VectorXd(4) << 4, 3, 2, 1).finished();

  TEST_CASE("greedy clustering by largest displacement") {
    const auto c = optimark::cluster_markers(R, d, 0.55, optimark::GreedyMaxDisplacement{});
    REQUIRE(c.clusters.size() == 2);
    CHECK(c.clusters[0].representative == 0);
    CHECK(c.clusters[0].members == v({0, 2, 3}));
    CHECK(c.clusters[1].representative == 1);
    CHECK(c.clusters[1].members == v({1}));
    CHECK(c.assignment == v({0, 1, 0, 0}));
  }

  TEST_CASE("reallocation moves a member to its best representative") {
    const auto c = optimark::cluster_markers(R, d, 0.55);  // SeedClustering
    REQUIRE(c.clusters.size() == 2);
    CHECK(c.clusters[0].members == v({0, 3}));
    CHECK(c.clusters[1].members == v({1, 2}));
    CHECK(c.assignment == v({0, 1, 1, 0}));
  }

  TEST_CASE("a similarity equal to the threshold joins (R >= tau)") {
    const auto c = optimark::cluster_markers(R, d, 0.5, optimark::GreedyMaxDisplacement{});
    REQUIRE(c.clusters.size() == 1);  // .5, .9 and .6 all >= .5
    CHECK(c.clusters[0].members == v({0, 1, 2, 3}));
  }

  TEST_CASE("ties: equal displacement picks the lowest index - equal similarity the earliest cluster") {
    // All displacements equal: rep 0 first. tau = 2: nothing joins 0 (all R0j = 1), so each
    // later marker in index order... 1 founds cluster 1 and takes 2 (R12 = 2 >= 2); 3 founds
    // cluster 2. Reallocation of 2: R21 = 2 vs R23 = 2 (tie) vs R20 = 1: earliest, cluster 1.
    const auto T = sym({{3, 1, 1, 1}, {1, 3, 2, 1}, {1, 2, 3, 2}, {1, 1, 2, 3}});
    const Eigen::VectorXd flat = Eigen::VectorXd::Constant(4, 7.0);
    const auto c = optimark::cluster_markers(T, flat, 2.0);
    REQUIRE(c.clusters.size() == 3);
    CHECK(c.clusters[0].representative == 0);
    CHECK(c.clusters[1].representative == 1);
    CHECK(c.clusters[2].representative == 3);
    CHECK(c.clusters[1].members == v({1, 2}));
  }

  TEST_CASE("every marker is in exactly one cluster - representatives in their own") {
    const auto c = optimark::cluster_markers(R, d, -10.0);  // everything similar: one cluster
    REQUIRE(c.clusters.size() == 1);
    CHECK(c.clusters[0].members.size() == 4);
    const auto all = optimark::cluster_markers(R, d, 10.0);  // nothing similar: singletons
    REQUIRE(all.clusters.size() == 4);
    for (std::size_t k = 0; k < 4; ++k) CHECK(all.clusters[k].members == v({all.clusters[k].representative}));
  }

  TEST_CASE("reallocation needs clusters - and sizes must agree") {
    optimark::Clustering empty;
    const Eigen::VectorXd d4 = d;
    CHECK_THROWS_WITH_AS(optimark::Reallocation{}(optimark::ClusterProblem<double>{R, d4, 0.5}, empty),
                         doctest::Contains("[optimark.cluster.reallocation_without_clusters]"),
                         optimark::invalid_input);
    optimark::Clustering no_clusters;  // the right size, but nothing to reallocate to
    no_clusters.assignment.assign(4, -1);
    CHECK_THROWS_WITH_AS(optimark::Reallocation{}(optimark::ClusterProblem<double>{R, d4, 0.5}, no_clusters),
                         doctest::Contains("[optimark.cluster.reallocation_without_clusters]"),
                         optimark::invalid_input);
    const Eigen::VectorXd d3 = Eigen::VectorXd::Ones(3);
    CHECK_THROWS_WITH_AS(optimark::cluster_markers(R, d3, 0.5), doctest::Contains("[optimark.cluster.size]"),
                         optimark::invalid_input);
    const RecordingRows rows(R);
    CHECK_THROWS_WITH_AS(optimark::ClusterProblem<double>(rows, d3, 0.5), doctest::Contains("[optimark.cluster.size]"),
                         optimark::invalid_input);
  }

  TEST_CASE("a row provider gives the clustering of the matrix - reading only representatives' rows") {
    // The worked example above: representatives 0 and 1. Greedy reads row 0 (cluster 0), then
    // row 1 (cluster 1); reallocation reads row 0 and row 1 again. No other row.
    const RecordingRows rows(R);
    optimark::Clustering c;
    optimark::SeedClustering{}(optimark::ClusterProblem<double>(rows, d, 0.55), c);
    CHECK(rows.asked == v({0, 1, 0, 1}));
    CHECK(c.assignment == v({0, 1, 1, 0}));
    CHECK(c.clusters[0].members == v({0, 3}));
    CHECK(c.clusters[1].members == v({1, 2}));
    // The tie example, through rows: the same three clusters as through the matrix.
    const auto T = sym({{3, 1, 1, 1}, {1, 3, 2, 1}, {1, 2, 3, 2}, {1, 1, 2, 3}});
    const Eigen::VectorXd flat = Eigen::VectorXd::Constant(4, 7.0);
    const RecordingRows trows(T);
    optimark::Clustering t;
    optimark::SeedClustering{}(optimark::ClusterProblem<double>(trows, flat, 2.0), t);
    CHECK(t.assignment == optimark::cluster_markers(T, flat, 2.0).assignment);
    CHECK(trows.asked == v({0, 1, 3, 0, 1, 3}));
  }

  TEST_CASE("ClusterProblem over a matrix: row(i) is R[i - :] - similarity(i - j) is R_ij") {
    // Not symmetric on purpose, so that a row read as a column would show.
    optimark::Matrix<double> A(3, 3);
    A << 1, 2, 3, 4, 5, 6, 7, 8, 9;
    const Eigen::VectorXd d3 = Eigen::VectorXd::Ones(3);
    const optimark::ClusterProblem<double> p(A, d3, 0.0);
    CHECK(p.size() == 3);
    const auto row = p.row(1);
    REQUIRE(row.size() == 3);
    CHECK(row(0) == 4);
    CHECK(row(1) == 5);
    CHECK(row(2) == 6);
    CHECK(p.similarity(2, 0) == 7);
    CHECK(p.similarity(0, 2) == 3);
    // Through a provider that only has row(): similarity(i, j) defaults to row(i)(j).
    const RecordingRows rows(A);
    const optimark::ClusterProblem<double> q(rows, d3, 0.0);
    CHECK(q.similarity(2, 0) == 7);
    CHECK(rows.asked == v({2}));
  }

  TEST_CASE("Compose exposes its policies") {
    optimark::SeedClustering seed;
    CHECK(std::string(seed.get<0>().name) == "greedy-max-displacement");
    CHECK(std::string(seed.get<1>().name) == "reallocation");
  }
}
