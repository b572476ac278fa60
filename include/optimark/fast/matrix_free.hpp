// Matrix-free clustering (method.md steps 3-9 without the m x m matrix), for dense inputs such
// as mesh-vertex trajectories (5k-100k markers), where R would not fit in memory.
//
// Greedy clustering and reallocation only read the rows of R that belong to representatives,
// and the mean off-diagonal correlation follows from column sums of the standardised data:
// with z^a_j = (x^a_j - mean) / (sigma sqrt(N)) (zero for a constant column, which correlates 0
// off the diagonal), r^a_ij = z^a_i . z^a_j and
//   sum_{i != j} R_ij = sum_a ( |sum_j z^a_j|^2 - sum_j |z^a_j|^2 )        (PearsonSum)
// so mu = that / (m (m - 1)), in O(N m). Each representative's row costs one pass over the
// region's data, O(N m); the whole clustering O(K N m) time and O(K m + N m) memory (K rows of
// R, plus the capture itself: when the region's frames are consecutive capture frames, as with
// stride 1 and no missing sample, the capture is read in place, otherwise the kept frames are
// copied once, [N, 3m]).
//
// Agreement with the matrix path (LayoutOptimizer with any covariance kernel): the same
// definitions and the same tie rules (representative: largest displacement, lowest index;
// reallocation: earliest cluster on equal similarity); displacements are bitwise equal, rows
// of R and mu agree to rounding (relative ~1e-14 in double, ~1e-6 in float), because the sums
// are formed in a different order. Clusters are therefore identical unless some R_ij lies
// within that rounding of tau, or two representatives' similarities to a marker tie within it
// (tests/fast/matrix_free.cpp checks the margin, then equality).
//
//   optimark::MatrixFreeCorrelation<double> r(capture, region, stride);
//   double mu = r.mean_correlation();
//   optimark::Clustering c = optimark::cluster_matrix_free(r, refinement * mu);
//
// LayoutOptimizer uses this path by itself for regions of more than
// LayoutParameters::matrix_free_threshold markers (default 4096).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <type_traits>
#include <vector>

#include "../cluster.hpp"
#include "../errors.hpp"
#include "../regions.hpp"
#include "../sample.hpp"
#include "../types.hpp"

namespace optimark {

/// Rows of a region's consolidated correlation R on demand, its mean off-diagonal value and
/// its displacements, without forming R. Scalar is the precision of R (as in LayoutOptimizer:
/// positions are rounded to Scalar first, exactly as sample_region<Scalar> does).
/// `metric_scale`: 1 = PearsonSum (R = r^x + r^y + r^z, diagonal 3), 1/3 = PearsonMean
/// (R = (r^x + r^y + r^z) / 3).
template <typename Scalar = double>
class MatrixFreeCorrelation {
 public:
  /// Frames 0, stride, 2*stride, ... of `capture`, minus every frame where a marker of `region`
  /// is missing (method.md step 1). Throws invalid_input "parameters.stride" /
  /// "region.too_few_frames" like sample_region. `capture` must outlive this object.
  MatrixFreeCorrelation(const Capture& capture, const ResolvedRegion& region, Index stride,
                        double metric_scale = 1.0)
      : scale_(metric_scale) {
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
    statistics();
  }

  Index size() const { return m_; }
  Index frame_count() const { return n_; }
  Index sampled_frames() const { return sampled_; }
  /// Capture frames kept (t_0 first), size N.
  const std::vector<Index>& frames() const { return frames_; }
  /// d, size = [m], mm (method.md step 7), with the arithmetic of max_displacement.
  const Eigen::VectorXd& displacement() const { return displacement_; }
  /// mu = mean of R_ij over i != j (0 when m = 1).
  double mean_correlation() const { return mean_correlation_; }

  /// Row i of R, size = [m]: out[j] = R_ij (out[i] = the diagonal, 3 * metric_scale).
  /// One pass over the region's data.
  void row(Index i, Scalar* out) const {
    const double n = double(n_);
    Eigen::VectorXd c[3];
    for (Index a = 0; a < 3; ++a)  // the representative's column, centred, / n, / sigma_i
      c[a] = (column(3 * i + a).array() - mean_(3 * i + a)) * (inv_sigma_(3 * i + a) / n);
    for (Index j = 0; j < m_; ++j) {
      Scalar r[3];
      for (Index a = 0; a < 3; ++a) {
        const Index col = 3 * j + a;
        const double inv = inv_sigma_(col);
        if (inv == 0 || inv_sigma_(3 * i + a) == 0) {
          r[a] = Scalar(0);  // zero-variance rule
          continue;
        }
        const double s = (column(col).array() - mean_(col)).matrix().dot(c[a]);
        r[a] = Scalar(std::clamp(s * inv, -1.0, 1.0));
      }
      out[j] = consolidate(r);
    }
    const Scalar ones[3] = {Scalar(1), Scalar(1), Scalar(1)};
    out[i] = consolidate(ones);
  }

 private:
  Scalar consolidate(const Scalar* r) const {
    const Scalar sum = r[0] + r[1] + r[2];
    return scale_ == 1.0 ? sum : Scalar(sum / Scalar(3));
  }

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
    double trace = 0;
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
        trace += z.squaredNorm();
      }
    }
    double off = -trace;
    for (const auto& s : colsum) off += s.squaredNorm();
    mean_correlation_ = m_ < 2 ? 0.0 : scale_ * off / (double(m_) * double(m_ - 1));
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

  double scale_ = 1.0;
  Index m_ = 0, n_ = 0, sampled_ = 0;
  std::vector<Index> frames_;
  std::vector<const double*> cols_;  // column (3j + a): N values (mm), marker j, axis a
  Eigen::MatrixXd copy_;             // [N, 3m] when frames are not consecutive, else empty
  Eigen::VectorXd mean_;             // size = [3m]: per-column means (mm)
  Eigen::VectorXd inv_sigma_;        // size = [3m]: 1/sigma (1/mm), 0 for a constant column
  Eigen::VectorXd displacement_;     // size = [m], mm
  double mean_correlation_ = 0;
};

/// The seed clustering (GreedyMaxDisplacement then Reallocation, method.md steps 8-9) on rows
/// computed on demand: one row of R per representative, kept for the reallocation.
template <typename Scalar>
Clustering cluster_matrix_free(const MatrixFreeCorrelation<Scalar>& r, double threshold) {
  const Index m = r.size();
  const Eigen::VectorXd& d = r.displacement();
  std::vector<Index> order(static_cast<std::size_t>(m));
  std::iota(order.begin(), order.end(), Index(0));
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return d(a) > d(b); });
  Clustering out;
  out.assignment.assign(std::size_t(m), -1);
  std::vector<std::vector<Scalar>> rows;  // rows[k] = R[rep_k, :]
  std::size_t next = 0;
  for (Index left = m; left > 0;) {
    while (out.assignment[std::size_t(order[next])] >= 0) ++next;
    const Index rep = order[next];
    const Index k = Index(out.clusters.size());
    out.clusters.push_back(Cluster{rep, {}});
    rows.emplace_back(std::size_t(m));
    std::vector<Scalar>& row = rows.back();
    r.row(rep, row.data());
    for (Index j = 0; j < m; ++j)
      if (out.assignment[std::size_t(j)] < 0 && (j == rep || double(row[std::size_t(j)]) >= threshold)) {
        out.assignment[std::size_t(j)] = k;
        --left;
      }
  }
  std::vector<bool> is_rep(std::size_t(m), false);
  for (const Cluster& c : out.clusters) is_rep[std::size_t(c.representative)] = true;
  for (Index j = 0; j < m; ++j) {
    if (is_rep[std::size_t(j)]) continue;
    std::size_t best = 0;
    for (std::size_t k = 1; k < rows.size(); ++k)
      if (rows[k][std::size_t(j)] > rows[best][std::size_t(j)]) best = k;
    out.assignment[std::size_t(j)] = Index(best);
  }
  out.rebuild_members();
  return out;
}

}  // namespace optimark
