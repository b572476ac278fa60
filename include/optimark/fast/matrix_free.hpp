// Matrix-free clustering (method.md steps 3-9 without the m x m matrix), for dense inputs such
// as mesh-vertex trajectories (5k-100k markers), where R would not fit in memory.
//
// Cluster policies read R through ClusterProblem (cluster.hpp): rows R[i, :] and entries R_ij,
// never the matrix. MatrixFreeCorrelation is a row provider (SimilarityRows) that computes a
// row when it is first asked for and keeps it, so any cluster policy runs on it unchanged.
// The metric must be a per-axis weighted sum of Pearson correlations (is_axis_weighted_metric,
// correlation.hpp: PearsonSum, PearsonMean or a user's metric with axis_weights()): a row of R
// is then the metric's consolidation of the rows of r^x, r^y, r^z, and the mean off-diagonal
// correlation follows from column sums of the standardised data: with
// z^a_j = (x^a_j - mean) / (sigma sqrt(N)) (zero for a constant column, which correlates 0 off
// the diagonal), r^a_ij = z^a_i . z^a_j and
//   sum_{i != j} R_ij = sum_a w_a ( |sum_j z^a_j|^2 - sum_j |z^a_j|^2 )
// so mu = that / (m (m - 1)), in O(N m).
//
// Cost. Each row computed is one pass over the region's data, O(N m), and is kept: a policy
// that reads K distinct rows costs O(K N m) time and O(K m + N m) memory (K rows of R, plus
// the capture itself: when the region's frames are consecutive capture frames, as with
// stride 1 and no missing sample, the capture is read in place, otherwise the kept frames are
// copied once, [N, 3m]). The seed policies (GreedyMaxDisplacement, Reallocation) read one row
// per cluster, K = the number of clusters. similarity(i, j) reads row i, or row j when only
// that one is kept (R is symmetric), so a policy that compares every marker with the
// representatives, as Reallocation does, computes no row beyond theirs. A caller that clusters
// many times (the target-count bisection of layout.hpp) bounds the rows kept between
// clusterings with trim(bytes), least recently used first.
//
// Agreement with the matrix path (LayoutOptimizer with any covariance kernel): the same
// definitions and the same tie rules (representative: largest displacement, lowest index;
// reallocation: earliest cluster on equal similarity); displacements are bitwise equal, rows
// of R and mu agree to rounding (relative ~1e-14 in double, ~1e-6 in float), because the sums
// are formed in a different order. Clusters are therefore identical unless some R_ij lies
// within that rounding of tau, or two representatives' similarities to a marker tie within it
// (tests/fast/matrix_free.cpp checks the margin, then equality, for the seed policies and for
// a policy and a metric written in the test).
//
//   optimark::MatrixFreeCorrelation<double> r(capture, region, stride);     // PearsonSum
//   double mu = r.mean_correlation();
//   optimark::Clustering c = optimark::cluster_matrix_free(r, refinement * mu);  // SeedClustering
//
// LayoutOptimizer uses this path by itself for regions of more than
// LayoutParameters::matrix_free_threshold markers (default 4096), with its own metric and
// cluster policy.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "../cluster.hpp"
#include "../correlation.hpp"
#include "../errors.hpp"
#include "../regions.hpp"
#include "../sample.hpp"
#include "../types.hpp"

namespace optimark {

namespace detail {
/// Checks that a metric's consolidate() is the weighted sum its axis_weights() declare, entry
/// by entry, on a probe of single rows: the matrix-free path relies on both. Throws
/// invalid_input "metric.axis_weights".
template <typename Scalar, typename Metric>
void check_axis_weights(const Metric& metric) {
  const std::array<double, 3> w = metric.axis_weights();
  const std::string who = std::string("metric '") + Metric::name + "'";
  for (double x : w)
    if (!std::isfinite(x))
      throw invalid_input("metric.axis_weights", who + ": axis weights must be finite");
  // Each axis alone, then a mixture of signs: R_j = sum_a w_a r^a_j.
  const Scalar probe[3][4] = {{1, 0, 0, Scalar(0.5)}, {0, 1, 0, Scalar(-0.25)}, {0, 0, 1, Scalar(0.75)}};
  AxisCorrelations<Scalar> r;
  for (std::size_t a = 0; a < 3; ++a) {
    r[a].resize(1, 4);
    for (Index j = 0; j < 4; ++j) r[a](0, j) = probe[a][j];
  }
  const Matrix<Scalar> got = metric.consolidate(std::move(r));
  const double tolerance =
      8 * double(Eigen::NumTraits<Scalar>::epsilon()) * (1 + std::abs(w[0]) + std::abs(w[1]) + std::abs(w[2]));
  bool same = got.rows() == 1 && got.cols() == 4;
  for (Index j = 0; same && j < 4; ++j) {
    double want = 0;
    for (std::size_t a = 0; a < 3; ++a) want += w[a] * double(probe[a][j]);
    same = std::abs(double(got(0, j)) - want) <= tolerance;
  }
  if (!same)
    throw invalid_input("metric.axis_weights",
                        who + " declares axis weights (" + std::to_string(w[0]) + ", " + std::to_string(w[1]) +
                            ", " + std::to_string(w[2]) +
                            ") but its consolidate() is not that weighted sum, entry by entry, on single rows: "
                            "the matrix-free path needs both to agree");
}
}  // namespace detail

/// Rows of a region's consolidated correlation R on demand, its mean off-diagonal value and
/// its displacements, without forming R. Scalar is the precision of R (as in LayoutOptimizer:
/// positions are rounded to Scalar first, exactly as sample_region<Scalar> does). Metric: a
/// per-axis weighted sum of Pearson correlations (is_axis_weighted_metric). default =
/// PearsonSum (R = r^x + r^y + r^z, diagonal 3).
///
/// Rows are kept once computed (row()) until trim() evicts the least recently used beyond a
/// byte bound; the object is not thread-safe and not copyable (it points into the capture, or
/// into its own copy of the kept frames).
template <typename Scalar = double, typename Metric = PearsonSum>
class MatrixFreeCorrelation final : public SimilarityRows<Scalar> {
  static_assert(is_axis_weighted_metric<Metric, Scalar>::value,
                "MatrixFreeCorrelation: the metric must be a per-axis weighted sum of Pearson correlations, "
                "declared by axis_weights() next to consolidate() (correlation.hpp); a metric that needs the "
                "sample, such as RvCoefficient, has no matrix-free path");

 public:
  using Row = typename SimilarityRows<Scalar>::Row;

  /// Frames 0, stride, 2*stride, ... of `capture`, minus every frame where a marker of `region`
  /// is missing (method.md step 1). Throws invalid_input "parameters.stride" /
  /// "region.too_few_frames" like sample_region, "metric.axis_weights" when the metric's
  /// consolidate() disagrees with its weights. `capture` must outlive this object.
  MatrixFreeCorrelation(const Capture& capture, const ResolvedRegion& region, Index stride, Metric metric = {})
      : metric_(std::move(metric)), weights_(metric_.axis_weights()) {
    detail::check_axis_weights<Scalar>(metric_);
    m_ = Index(region.markers.size());
    FrameSelection selected = select_frames(capture, region, stride);
    frames_ = std::move(selected.frames);
    sampled_ = selected.sampled;
    n_ = Index(frames_.size());
    // Columns: capture memory in place when the kept frames are consecutive, else one copy.
    const bool consecutive = frames_.back() - frames_.front() == n_ - 1;
    cols_.resize(std::size_t(3 * m_));
    if (consecutive) {
      for (Index j = 0; j < m_; ++j)
        for (Index a = 0; a < 3; ++a)
          cols_[std::size_t(3 * j + a)] =
              capture.positions.data() + (3 * region.markers[std::size_t(j)] + a) * capture.frames() + frames_.front();
    } else {
      copy_.resize(n_, 3 * m_);
      for (Index j = 0; j < m_; ++j)
        for (Index a = 0; a < 3; ++a) {
          for (Index i = 0; i < n_; ++i)
            copy_(i, 3 * j + a) = capture.positions(frames_[std::size_t(i)], 3 * region.markers[std::size_t(j)] + a);
          cols_[std::size_t(3 * j + a)] = copy_.col(3 * j + a).data();
        }
    }
    kept_.resize(std::size_t(m_));
    last_use_.assign(std::size_t(m_), 0);
    statistics();
  }
  MatrixFreeCorrelation(const MatrixFreeCorrelation&) = delete;
  MatrixFreeCorrelation& operator=(const MatrixFreeCorrelation&) = delete;

  Index size() const override { return m_; }
  Index frame_count() const { return n_; }
  Index sampled_frames() const { return sampled_; }
  /// Capture frames kept (t_0 first), size N.
  const std::vector<Index>& frames() const { return frames_; }
  /// d, size = [m], mm (method.md step 7), with the arithmetic of max_displacement.
  const Eigen::VectorXd& displacement() const { return displacement_; }
  /// mu = mean of R_ij over i != j (0 when m = 1).
  double mean_correlation() const { return mean_correlation_; }
  const Metric& metric() const { return metric_; }

  /// Row i of R, size = [m], computed on first use (one pass over the region's data) and
  /// kept: the view stays valid until trim() evicts the row (never, without trim()).
  Row row(Index i) const override {
    OPTIMARK_ASSERT(i >= 0 && i < m_);
    std::unique_ptr<Scalar[]>& r = kept_[std::size_t(i)];
    if (!r) {
      r.reset(new Scalar[std::size_t(m_)]);
      compute_row(i, r.get());
      ++rows_computed_;
      peak_rows_ = std::max(peak_rows_, ++rows_kept_);
    }
    last_use_[std::size_t(i)] = ++clock_;
    return Row(r.get(), m_, Eigen::InnerStride<>(1));
  }

  /// R_ij from row i, or from row j when only that one is kept (R is symmetric; the two agree
  /// to rounding), computing row i when neither is.
  Scalar similarity(Index i, Index j) const override {
    if (!kept_[std::size_t(i)] && kept_[std::size_t(j)]) return row(j)(i);
    return row(i)(j);
  }

  /// Rows kept now (the K of the cost model, without trim()).
  Index rows_kept() const { return rows_kept_; }
  /// Rows computed so far, a row evicted by trim() and asked for again counted again.
  Index rows_computed() const { return rows_computed_; }
  /// The most rows kept at once so far.
  Index peak_rows_kept() const { return peak_rows_; }
  /// Bytes of one kept row (m values of Scalar).
  std::size_t row_bytes() const { return std::size_t(m_) * sizeof(Scalar); }

  /// Evicts the least recently used rows (by their last row() call) until the kept rows take at
  /// most `max_bytes`, and returns the rows evicted. Views of evicted rows become invalid, so a
  /// caller trims between clusterings, not within one: a clustering keeps every row it reads
  /// (the seed policies read one per cluster), and trim() bounds what is kept across them,
  /// where nearby refinement factors share most representatives (layout.hpp's target-count
  /// bisection). Deterministic: the order of use decides, not the clock.
  Index trim(std::size_t max_bytes) const {
    const std::size_t keep = row_bytes() == 0 ? std::size_t(m_) : max_bytes / row_bytes();
    if (std::size_t(rows_kept_) <= keep) return 0;
    std::vector<std::pair<std::uint64_t, Index>> used;  // (last use, marker) of the kept rows
    used.reserve(std::size_t(rows_kept_));
    for (Index i = 0; i < m_; ++i)
      if (kept_[std::size_t(i)]) used.emplace_back(last_use_[std::size_t(i)], i);
    std::sort(used.begin(), used.end());
    const std::size_t evict = used.size() - keep;
    for (std::size_t k = 0; k < evict; ++k) kept_[std::size_t(used[k].second)].reset();
    rows_kept_ -= Index(evict);
    return Index(evict);
  }

  /// Row i of R into out[0..m) (out[i] = the diagonal, the consolidation of three 1s), without
  /// keeping it. One pass over the region's data.
  void compute_row(Index i, Scalar* out) const {
    const double n = double(n_);
    Eigen::VectorXd c[3];
    AxisCorrelations<Scalar> r;  // rows i of r^x, r^y, r^z, each size = [1, m]
    for (Index a = 0; a < 3; ++a) {  // the representative's column, centred, / n, / sigma_i
      c[a] = (column(3 * i + a).array() - mean_(3 * i + a)) * (inv_sigma_(3 * i + a) / n);
      r[std::size_t(a)].resize(1, m_);
    }
    // Marker by marker: its three columns lie side by side in memory.
    for (Index j = 0; j < m_; ++j)
      for (Index a = 0; a < 3; ++a) {
        const Index col = 3 * j + a;
        const double inv = inv_sigma_(col);
        Scalar& out_ja = r[std::size_t(a)](0, j);
        if (inv == 0 || inv_sigma_(3 * i + a) == 0) {
          out_ja = Scalar(0);  // zero-variance rule
          continue;
        }
        const double s = (column(col).array() - mean_(col)).matrix().dot(c[a]);
        out_ja = Scalar(std::clamp(s * inv, -1.0, 1.0));
      }
    for (auto& ra : r) ra(0, i) = Scalar(1);
    const Matrix<Scalar> R = metric_.consolidate(std::move(r));
    OPTIMARK_ASSERT(R.rows() == 1 && R.cols() == m_);
    std::copy(R.data(), R.data() + m_, out);
  }

 private:
  /// Column (3j + a) as the matrix path sees it: rounded to Scalar, in double (an expression).
  auto column(Index col) const {
    const Eigen::Map<const Eigen::VectorXd> x(cols_[std::size_t(col)], n_);
    if constexpr (std::is_same<Scalar, double>::value) return x;
    else return x.template cast<Scalar>().template cast<double>();
  }

  void statistics() {
    const double n = double(n_);
    mean_.resize(3 * m_);
    inv_sigma_.resize(3 * m_);
    Eigen::VectorXd colsum[3];
    for (auto& s : colsum) s = Eigen::VectorXd::Zero(n_);
    double trace[3] = {0, 0, 0};  // sum_j |z^a_j|^2 per axis
    double trace_all = 0;         // the same over all columns, in column order
    const double root = 1.0 / std::sqrt(n);
    Eigen::VectorXd z(n_);
    for (Index col = 0; col < 3 * m_; ++col) {
      const auto x = column(col);
      const double mu = x.sum() / n;
      const double var = (x.array() - mu).square().sum() / n;
      const bool constant = x.minCoeff() == x.maxCoeff();
      mean_(col) = mu;
      inv_sigma_(col) = (constant || !(var > 0)) ? 0.0 : 1.0 / std::sqrt(var);
      if (inv_sigma_(col) != 0) {
        z = (x.array() - mu) * (inv_sigma_(col) * root);
        colsum[col % 3] += z;
        const double sq = z.squaredNorm();
        trace[col % 3] += sq;
        trace_all += sq;
      }
    }
    const double pairs = double(m_) * double(m_ - 1);
    if (m_ < 2) {
      mean_correlation_ = 0.0;
    } else if (weights_[0] == weights_[1] && weights_[1] == weights_[2]) {
      // Equal weights: w * (sum of the three axes), summed as before weights existed, so that
      // PearsonSum and PearsonMean keep their last digits.
      double off = -trace_all;
      for (const auto& s : colsum) off += s.squaredNorm();
      mean_correlation_ = weights_[0] * off / pairs;
    } else {
      double off = 0;
      for (std::size_t a = 0; a < 3; ++a) off += weights_[a] * (colsum[a].squaredNorm() - trace[a]);
      mean_correlation_ = off / pairs;
    }
    displacement_ = Eigen::VectorXd::Zero(m_);
    for (Index j = 0; j < m_; ++j) {  // the arithmetic of max_displacement
      const double* x[3] = {cols_[std::size_t(3 * j)], cols_[std::size_t(3 * j + 1)], cols_[std::size_t(3 * j + 2)]};
      double dj = 0;
      for (Index t = 1; t < n_; ++t) {
        double s = 0;
        for (std::size_t a = 0; a < 3; ++a) {
          const double delta = double(Scalar(x[a][t])) - double(Scalar(x[a][0]));
          s += delta * delta;
        }
        if (std::isfinite(s)) dj = std::max(dj, std::sqrt(s));
      }
      displacement_(j) = dj;
    }
  }

  Metric metric_;
  std::array<double, 3> weights_;
  Index m_ = 0, n_ = 0, sampled_ = 0;
  std::vector<Index> frames_;
  std::vector<const double*> cols_;  // column (3j + a): N values (mm), marker j, axis a
  Eigen::MatrixXd copy_;             // [N, 3m] when frames are not consecutive, else empty
  Eigen::VectorXd mean_;             // size = [3m]: per-column means (mm)
  Eigen::VectorXd inv_sigma_;        // size = [3m]: 1/sigma (1/mm), 0 for a constant column
  Eigen::VectorXd displacement_;     // size = [m], mm
  double mean_correlation_ = 0;
  mutable std::vector<std::unique_ptr<Scalar[]>> kept_;  // size = [m]: marker i's row of R, or null
  mutable std::vector<std::uint64_t> last_use_;          // size = [m]: clock_ at its last row() call
  mutable std::uint64_t clock_ = 0;
  mutable Index rows_kept_ = 0, rows_computed_ = 0, peak_rows_ = 0;
};

/// Runs a cluster policy (default: the seed clustering, GreedyMaxDisplacement then
/// Reallocation, method.md steps 8-9) on rows computed on demand, at threshold tau.
template <typename Policy = SeedClustering, typename Scalar, typename Metric>
Clustering cluster_matrix_free(const MatrixFreeCorrelation<Scalar, Metric>& r, double threshold,
                               const Policy& policy = {}) {
  Clustering c;
  policy(ClusterProblem<Scalar>(r, r.displacement(), threshold), c);
  return c;
}

}  // namespace optimark
