// Evaluation: how well a layout of K markers reconstructs the motion of every dense marker.
//
// The protocol (also written into the evaluate command's JSON "protocol"):
//   1. Frames: every `stride`-th frame (as in the layout, default 5), dropping frames where any
//      evaluated marker is missing (listwise). The first kept frame t_0 is the rest pose.
//      Evaluated markers: every marker of the region map (excluded markers are not), in region
//      order.
//   2. Displacements d_j(t) = p_j(t) - p_j(t_0) (mm), size = [N, 3M], column 3j + a.
//   3. k = `folds` (default 5) contiguous blocks of the kept frames (block b = rows
//      [b N / k, (b + 1) N / k)). For each block: fit on the other k - 1, test on it.
//   4. Reconstruction of every marker's displacement from the layout markers' displacements:
//      (a) influence (the paper's direct mapping, no fitting): d^_j(t) = sum_k w_k(x_j) d_k(t),
//          with the influence weights of rig/influence.hpp (WendlandC2, default radius) evaluated at
//          the dense markers' rest positions; each dense marker's cluster is the layout's own
//          (seed method) or, for layouts without clusters, the selected marker it correlates
//          with most (PearsonSum over the kept frames; the method's step-9 rule, face-wide).
//      (b) linear: the best linear map, least squares with an intercept and a ridge term,
//          per output coordinate over all 3K inputs, fitted on the training blocks:
//          B = argmin |Yc - Xc B|^2 + lambda |B|^2 (Xc, Yc centred on the training means),
//          lambda = ridge * trace(Xc^T Xc) / (3K), ridge default = 1e-6 (relative, so that it
//          does not depend on units or frame count); intercept = mean(Y) - mean(X) B.
//   5. Error = the 3D Euclidean distance |d^_j(t) - d_j(t)| (mm), over every test frame and
//      every evaluated marker (the layout markers included): RMSE, mean, 95th percentile
//      (linear interpolation between order statistics) and max, overall and per region.
// Marker selection (baselines.hpp, greedy.hpp, the seed layout) sees all kept frames; only the
// reconstruction map is held out. Nested (training_data, nested_linear): each block's layout
// is chosen again on the other blocks alone, so the test frames choose nothing; that is the
// honest error of a method that looks at the motion (greedy minimises the plain one).
//
// Two forms. With M markers and N kept frames, the dense form holds the [M, M] similarity and
// lets the methods form [3M, 3M] covariances and Grams: at 35,709 markers that is 10.2 GB for
// the similarity alone. Every quantity the methods need also has an N-dimensional form, since
// the displacements [N, 3M] have rank at most N: the frame space form holds the per-column
// statistics and the frame Gram D D^T [N, N] instead, computes similarity columns when asked
// (similarity_columns: the K columns of a layout, O(N M K)), and the methods work with N x N
// matrices (eval/fold_error.hpp, select/optimizer.hpp, ...). Memory: O(N M + K M + N^2).
// EvaluationForm::automatic takes frame space above EvaluationProtocol::dense_marker_limit
// markers when N < 3M, the dense form otherwise, so that every capture that fits the dense form
// keeps its numbers. Both forms choose the same layouts where both run, up to near-ties within
// rounding (tests/eval/frame_space.cpp); their numbers agree to rounding, not bit for bit.
// In frame space the correlation is computed from the displacements (positions minus the rest
// pose, which no correlation sees), the dense form from the positions.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "../correlation.hpp"
#include "../errors.hpp"
#include "../fast/default_kernel.hpp"
#include "../regions.hpp"
#include "../sample.hpp"
#include "../types.hpp"

namespace optimark {

/// How the methods hold what they need of a capture (see "Two forms" at the top).
enum class EvaluationForm {
  automatic,   // frame space when there are more than dense_marker_limit markers and N < 3M
  dense,       // [M, M] similarity, [3M, 3M] covariances: the form of every capture until 0.1
  frame_space  // nothing of size M x M: N x N Grams and the [N, 3M] displacements
};

struct EvaluationProtocol {
  /// Use frames 0, stride, 2 stride, ... (>= 1). default = 5.
  Index stride = 5;
  /// Contiguous blocks for cross-validation (>= 2). default = 5.
  Index folds = 5;
  /// Relative ridge term of the linear map (>= 0). default = 1e-6.
  double ridge = 1e-6;
  /// The form (EvaluationForm::automatic chooses by size). default = automatic.
  EvaluationForm form = EvaluationForm::automatic;
  /// automatic: the dense form up to this many markers (at 2048 the dense covariance of the
  /// optimiser is [6144, 6144], 302 MB; every capture of docs/evaluation.md is far below, so
  /// their numbers are the dense form's). default = 2048.
  Index dense_marker_limit = 2048;
};

/// A capture prepared for evaluation (protocol steps 1-3).
struct EvaluationData {
  EvaluationProtocol protocol;
  std::vector<std::string> markers;  // size = [M]: evaluated markers, region order
  std::vector<Index> capture_index;  // size = [M]
  std::vector<Index> region;         // size = [M]: region number of each marker
  std::vector<std::string> regions;  // region names
  std::vector<Index> frames;         // size = [N]: kept capture frames; frames[0] = t_0
  Eigen::MatrixXd rest;              // size = [M, 3], mm: positions at t_0
  Eigen::MatrixXd displacement;      // size = [N, 3M], mm: column 3j + a
  std::vector<Index> fold_begin;     // size = [folds + 1]
  Eigen::MatrixXd similarity;        // size = [M, M]: PearsonSum R over the kept frames (dense form; empty in frame space)
  /// Frame space (see the top): true when the methods work on N x N Grams, never M x M.
  bool frame_space = false;
  /// Frame space: per displacement column c = 3j + a, its mean (mm) and 1 / (sigma sqrt(N))
  /// (1/mm; 0 for a constant column), so that r^a_ij = z_i . z_j, z = (x - mean) * scale.
  Eigen::VectorXd column_mean, column_scale;  // size = [3M] each (frame space), else empty
  /// Frame space: D D^T, size = [N, N] (mm^2), the displacements' frame Gram; else empty.
  Eigen::MatrixXd frame_gram;
  /// Several captures pooled (eval/by_input.hpp): their names, and where each one's rows begin,
  /// size = [C + 1]; empty for one capture. Leave-one-capture-out's blocks are these rows.
  std::vector<std::string> inputs;
  std::vector<Index> input_begin;

  Index marker_count() const { return Index(markers.size()); }
  Index frame_count() const { return Index(frames.size()); }
  /// Index of `name` among the evaluated markers, or -1.
  Index find(const std::string& name) const {
    for (std::size_t i = 0; i < markers.size(); ++i)
      if (markers[i] == name) return Index(i);
    return -1;
  }
};

namespace detail {
/// Frame space: the column statistics and the frame Gram of e.displacement (EvaluationData's
/// column_mean, column_scale, frame_gram). The zero-variance rule of pearson(): a column whose
/// values are all equal has scale 0.
inline void frame_column_statistics(EvaluationData& e) {
  const Index n = e.displacement.rows(), q = e.displacement.cols();
  e.column_mean.resize(q);
  e.column_scale.resize(q);
  const double root = std::sqrt(double(n));
  for (Index c = 0; c < q; ++c) {
    const auto x = e.displacement.col(c);
    const double mu = x.sum() / double(n);
    const double var = (x.array() - mu).square().sum() / double(n);
    const bool constant = n == 0 || x.minCoeff() == x.maxCoeff();
    e.column_mean(c) = mu;
    e.column_scale(c) = (constant || !(var > 0)) ? 0.0 : 1.0 / (std::sqrt(var) * root);
  }
  e.similarity.resize(0, 0);
}

inline void frame_statistics(EvaluationData& e) {
  frame_column_statistics(e);
  const Index n = e.displacement.rows();
  e.frame_gram.setZero(n, n);
  e.frame_gram.selfadjointView<Eigen::Lower>().rankUpdate(e.displacement);
  e.frame_gram.triangularView<Eigen::StrictlyUpper>() = e.frame_gram.transpose();
}

/// As frame_statistics for e = the rows outside [b0, b1) of the data whose frame Gram is
/// `gram`: the Gram is that block of it (a frame Gram entry is a dot product of two frames).
inline void frame_statistics_of_rows(EvaluationData& e, const Eigen::MatrixXd& gram, Index b0, Index b1) {
  frame_column_statistics(e);
  std::vector<Index> keep;
  for (Index i = 0; i < gram.rows(); ++i)
    if (i < b0 || i >= b1) keep.push_back(i);
  e.frame_gram = gram(keep, keep);
}
}  // namespace detail

namespace detail {
/// Protocol steps 1-2 on `capture` with `regions`, shared by prepare_evaluation and
/// input_statistics (by_input.hpp): the evaluated markers in region order, the sample of every
/// `stride`-th frame (listwise), its first frame's positions and the displacements from them.
struct SampledDisplacements {
  std::vector<std::string> regions, markers;  // region names; evaluated markers, region order
  std::vector<Index> region, capture_index;   // size = [M] each
  RegionSample<double> sample;
  Eigen::MatrixXd rest;          // size = [M, 3], mm
  Eigen::MatrixXd displacement;  // size = [N, 3M], mm: column 3j + a
};

inline SampledDisplacements sampled_displacements(const Capture& capture, const RegionMap& regions, Index stride) {
  const ResolvedRegions resolved = resolve_regions(capture, regions);
  SampledDisplacements x;
  ResolvedRegion all{"all evaluated markers", {}};
  for (std::size_t r = 0; r < resolved.regions.size(); ++r) {
    x.regions.push_back(resolved.regions[r].name);
    for (Index m : resolved.regions[r].markers) {
      all.markers.push_back(m);
      x.region.push_back(Index(r));
      x.capture_index.push_back(m);
      x.markers.push_back(capture.marker_names[std::size_t(m)]);
    }
  }
  x.sample = sample_region<double>(capture, all, stride);
  const RegionSample<double>& s = x.sample;
  const Index n = s.frame_count(), m = s.marker_count();
  x.rest.resize(m, 3);
  x.displacement.resize(n, 3 * m);
  for (Index j = 0; j < m; ++j)
    for (Index a = 0; a < 3; ++a) {
      x.rest(j, a) = s.axis[std::size_t(a)](0, j);
      x.displacement.col(3 * j + a) = s.axis[std::size_t(a)].col(j).array() - s.axis[std::size_t(a)](0, j);
    }
  return x;
}
}  // namespace detail

/// Protocol steps 1-3 on `capture` with `regions`. `kernel` computes the similarity's
/// covariances; default = DefaultKernel (SimdCovariance, 1 thread; SimdCovariance(threads)
/// for a team: the result is bitwise identical for any thread count).
template <typename Kernel = DefaultKernel>
EvaluationData prepare_evaluation(const Capture& capture, const RegionMap& regions,
                                  const EvaluationProtocol& protocol = {}, Kernel&& kernel = Kernel()) {
  require_stride(protocol.stride);
  if (protocol.folds < 2)
    throw invalid_input("evaluate.folds", "cross-validation needs at least 2 blocks, got " + std::to_string(protocol.folds));
  if (!(protocol.ridge >= 0) || !std::isfinite(protocol.ridge))
    throw invalid_input("evaluate.ridge", "the ridge term must be a finite number >= 0, got " + std::to_string(protocol.ridge));
  validate_capture(capture);
  detail::SampledDisplacements x = detail::sampled_displacements(capture, regions, protocol.stride);
  const RegionSample<double>& s = x.sample;
  const Index n = s.frame_count(), m = s.marker_count();
  if (n < protocol.folds * 2)
    throw invalid_input("evaluate.too_few_frames",
                        std::to_string(n) + " usable frame(s) (stride " + std::to_string(protocol.stride) +
                            ", frames with a missing marker dropped) for " + std::to_string(protocol.folds) +
                            " blocks; at least " + std::to_string(2 * protocol.folds) + " are needed");
  EvaluationData e;
  e.protocol = protocol;
  e.regions = std::move(x.regions);
  e.markers = std::move(x.markers);
  e.region = std::move(x.region);
  e.capture_index = std::move(x.capture_index);
  e.frames = s.frames;
  e.rest = std::move(x.rest);
  e.displacement = std::move(x.displacement);
  for (Index b = 0; b <= protocol.folds; ++b) e.fold_begin.push_back(b * n / protocol.folds);
  e.frame_space = protocol.form == EvaluationForm::frame_space ||
                  (protocol.form == EvaluationForm::automatic && m > protocol.dense_marker_limit && n < 3 * m);
  if (e.frame_space) detail::frame_statistics(e);
  else e.similarity = correlation(s, PearsonSum{}, kernel);
  return e;
}

/// R(:, markers) of PearsonSum over d's kept frames, size = [M, K]: the stored matrix's columns
/// in the dense form; in frame space computed from the standardised displacements, O(N M K)
/// (per axis one product [M, N] x [N, K]), with the rules of pearson(): a constant column
/// correlates 0 off the diagonal, per-axis values clamped to [-1, 1], R_jj = 3.
inline Eigen::MatrixXd similarity_columns(const EvaluationData& d, const std::vector<Index>& markers) {
  const Index m = d.marker_count(), k = Index(markers.size());
  for (Index j : markers)
    if (j < 0 || j >= m)
      throw invalid_input("evaluate.marker", "marker index " + std::to_string(j) + " outside [0, " + std::to_string(m) + ")");
  if (!d.frame_space) return d.similarity(Eigen::all, markers);
  const Index n = d.frame_count();
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(m, k);
  using Strided = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
  for (Index a = 0; a < 3; ++a) {
    Eigen::MatrixXd z(n, k);  // the chosen markers' standardised columns of axis a
    Eigen::RowVectorXd zsum(k);
    for (Index c = 0; c < k; ++c) {
      const Index col = 3 * markers[std::size_t(c)] + a;
      z.col(c) = (d.displacement.col(col).array() - d.column_mean(col)) * d.column_scale(col);
      zsum(c) = z.col(c).sum();
    }
    const Strided x(d.displacement.data() + a * n, n, m, Eigen::OuterStride<>(3 * n));  // axis a of every marker
    const Eigen::MatrixXd p = x.transpose() * z;                                           // [M, K]
    for (Index c = 0; c < k; ++c) {
      const Index sel = markers[std::size_t(c)];
      const bool sel_constant = d.column_scale(3 * sel + a) == 0;
      for (Index j = 0; j < m; ++j) {
        const double sj = d.column_scale(3 * j + a);
        if (j == sel) r(j, c) += 1.0;
        else if (sj != 0 && !sel_constant)  // sum_t (x_t - mean_j) z_t = x . z - mean_j sum(z)
          r(j, c) += std::clamp((p(j, c) - d.column_mean(3 * j + a) * zsum(c)) * sj, -1.0, 1.0);
      }
    }
  }
  return r;
}

/// R(rows, cols) of PearsonSum, size = [|rows|, |cols|], as similarity_columns (the same rules),
/// for a few markers: O(N |rows| |cols|) in frame space.
inline Eigen::MatrixXd similarity_block(const EvaluationData& d, const std::vector<Index>& rows,
                                        const std::vector<Index>& cols) {
  if (!d.frame_space) return d.similarity(rows, cols);
  const Index n = d.frame_count();
  const auto standardised = [&](const std::vector<Index>& markers, Index a) {
    Eigen::MatrixXd z(n, Index(markers.size()));
    for (std::size_t c = 0; c < markers.size(); ++c) {
      const Index col = 3 * markers[c] + a;
      z.col(Index(c)) = (d.displacement.col(col).array() - d.column_mean(col)) * d.column_scale(col);
    }
    return z;
  };
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(Index(rows.size()), Index(cols.size()));
  for (Index a = 0; a < 3; ++a) {
    const Eigen::MatrixXd p = standardised(rows, a).transpose() * standardised(cols, a);
    for (Index i = 0; i < r.rows(); ++i)
      for (Index j = 0; j < r.cols(); ++j)
        r(i, j) += rows[std::size_t(i)] == cols[std::size_t(j)] ? 1.0 : std::clamp(p(i, j), -1.0, 1.0);
  }
  return r;
}

/// The mean off-diagonal PearsonSum of the markers `markers` (indices into d.markers; 0 for
/// fewer than 2): from the stored matrix in the dense form; in frame space from column sums of
/// the standardised displacements, O(N m): sum_{i != j} R_ij = sum_a (|sum_j z^a_j|^2 - sum_j |z^a_j|^2)
/// (fast/matrix_free.hpp's rule; unclamped, so equal to the clamped sum to rounding).
inline double mean_similarity(const EvaluationData& d, const std::vector<Index>& markers) {
  const Index m = Index(markers.size());
  if (m < 2) return 0.0;
  double off = 0;
  if (!d.frame_space) {
    for (Index j : markers)
      for (Index i : markers)
        if (i != j) off += d.similarity(i, j);
  } else {
    const Index n = d.frame_count();
    for (Index a = 0; a < 3; ++a) {
      Eigen::VectorXd sum = Eigen::VectorXd::Zero(n);
      double diag = 0;
      for (Index j : markers) {
        const Index col = 3 * j + a;
        if (d.column_scale(col) == 0) continue;
        const Eigen::VectorXd z = (d.displacement.col(col).array() - d.column_mean(col)) * d.column_scale(col);
        sum += z;
        diag += z.squaredNorm();
      }
      off += sum.squaredNorm() - diag;
    }
  }
  return off / (double(m) * double(m - 1));
}

}  // namespace optimark
