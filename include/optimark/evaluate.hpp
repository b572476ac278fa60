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
//          with the influence weights of influence.hpp (WendlandC2, default radius) evaluated at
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
// Marker selection (baselines.hpp, select.hpp, the seed layout) sees all kept frames; only the
// reconstruction map is held out. Nested (training_data, nested_linear): each block's layout
// is chosen again on the other blocks alone, so the test frames choose nothing; that is the
// honest error of a method that looks at the motion (greedy minimises the plain one).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "correlation.hpp"
#include "errors.hpp"
#include "influence.hpp"
#include "regions.hpp"
#include "sample.hpp"
#include "types.hpp"

namespace optimark {

struct EvaluationProtocol {
  /// Use frames 0, stride, 2 stride, ... (>= 1). default = 5.
  Index stride = 5;
  /// Contiguous blocks for cross-validation (>= 2). default = 5.
  Index folds = 5;
  /// Relative ridge term of the linear map (>= 0). default = 1e-6.
  double ridge = 1e-6;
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
  Eigen::MatrixXd similarity;        // size = [M, M]: PearsonSum R over the kept frames

  Index marker_count() const { return Index(markers.size()); }
  Index frame_count() const { return Index(frames.size()); }
  /// Index of `name` among the evaluated markers, or -1.
  Index find(const std::string& name) const {
    for (std::size_t i = 0; i < markers.size(); ++i)
      if (markers[i] == name) return Index(i);
    return -1;
  }
};

/// Protocol steps 1-3 on `capture` with `regions`.
inline EvaluationData prepare_evaluation(const Capture& capture, const RegionMap& regions,
                                         const EvaluationProtocol& protocol = {}) {
  if (protocol.stride < 1)
    throw invalid_input("evaluate.stride", "stride must be at least 1, got " + std::to_string(protocol.stride));
  if (protocol.folds < 2)
    throw invalid_input("evaluate.folds", "cross-validation needs at least 2 blocks, got " + std::to_string(protocol.folds));
  if (!(protocol.ridge >= 0) || !std::isfinite(protocol.ridge))
    throw invalid_input("evaluate.ridge", "the ridge term must be a finite number >= 0, got " + std::to_string(protocol.ridge));
  validate_capture(capture);
  const ResolvedRegions resolved = resolve_regions(capture, regions);
  EvaluationData e;
  e.protocol = protocol;
  ResolvedRegion all{"all evaluated markers", {}};
  for (std::size_t r = 0; r < resolved.regions.size(); ++r) {
    e.regions.push_back(resolved.regions[r].name);
    for (Index m : resolved.regions[r].markers) {
      all.markers.push_back(m);
      e.region.push_back(Index(r));
      e.capture_index.push_back(m);
      e.markers.push_back(capture.marker_names[std::size_t(m)]);
    }
  }
  const RegionSample<double> s = sample_region<double>(capture, all, protocol.stride);
  const Index n = s.frame_count(), m = s.marker_count();
  if (n < protocol.folds * 2)
    throw invalid_input("evaluate.too_few_frames",
                        std::to_string(n) + " usable frame(s) (stride " + std::to_string(protocol.stride) +
                            ", frames with a missing marker dropped) for " + std::to_string(protocol.folds) +
                            " blocks; at least " + std::to_string(2 * protocol.folds) + " are needed");
  e.frames = s.frames;
  e.rest.resize(m, 3);
  e.displacement.resize(n, 3 * m);
  for (Index j = 0; j < m; ++j)
    for (Index a = 0; a < 3; ++a) {
      e.rest(j, a) = s.axis[std::size_t(a)](0, j);
      e.displacement.col(3 * j + a) = s.axis[std::size_t(a)].col(j).array() - s.axis[std::size_t(a)](0, j);
    }
  for (Index b = 0; b <= protocol.folds; ++b) e.fold_begin.push_back(b * n / protocol.folds);
  e.similarity = correlation(s);
  return e;
}

// ---- errors -----------------------------------------------------------------------------------

struct ErrorStats {
  double rmse_mm = 0, mean_mm = 0, p95_mm = 0, max_mm = 0;
  Index samples = 0;
};

/// Statistics of 3D errors (mm).
inline ErrorStats error_stats(std::vector<double> errors) {
  ErrorStats s;
  s.samples = Index(errors.size());
  if (errors.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double e : errors) {
    sum += e;
    sum2 += e * e;
  }
  std::sort(errors.begin(), errors.end());
  const double pos = 0.95 * double(errors.size() - 1);
  const std::size_t lo = std::size_t(pos);
  const std::size_t hi = std::min(lo + 1, errors.size() - 1);
  s.p95_mm = errors[lo] + (pos - double(lo)) * (errors[hi] - errors[lo]);
  s.rmse_mm = std::sqrt(sum2 / double(errors.size()));
  s.mean_mm = sum / double(errors.size());
  s.max_mm = errors.back();
  return s;
}

struct ReconstructionReport {
  ErrorStats overall;
  std::vector<ErrorStats> per_region;  // in EvaluationData::regions order
};

namespace detail {
inline void check_selection(const EvaluationData& d, const std::vector<Index>& selected) {
  if (selected.empty()) throw invalid_input("evaluate.empty_layout", "a layout needs at least one marker");
  for (std::size_t i = 0; i < selected.size(); ++i) {
    if (selected[i] < 0 || selected[i] >= d.marker_count())
      throw invalid_input("evaluate.marker", "layout marker index " + std::to_string(selected[i]) + " outside [0, " +
                                                 std::to_string(d.marker_count()) + ")");
    for (std::size_t j = 0; j < i; ++j)
      if (selected[j] == selected[i])
        throw invalid_input("evaluate.duplicate_marker", "marker '" + d.markers[std::size_t(selected[i])] +
                                                             "' is in the layout twice");
  }
}

/// Columns 3k..3k+2 of every selected marker.
template <typename Derived>
Eigen::MatrixXd selected_columns(const Eigen::MatrixBase<Derived>& disp, const std::vector<Index>& selected) {
  Eigen::MatrixXd x(disp.rows(), 3 * Index(selected.size()));
  for (std::size_t k = 0; k < selected.size(); ++k)
    x.middleCols<3>(3 * Index(k)) = disp.template middleCols<3>(3 * selected[k]);
  return x;
}

inline ReconstructionReport report_from(const EvaluationData& d, const std::vector<std::vector<double>>& per_region) {
  ReconstructionReport r;
  std::vector<double> all;
  for (const auto& e : per_region) {
    all.insert(all.end(), e.begin(), e.end());
    r.per_region.push_back(error_stats(e));
  }
  r.overall = error_stats(std::move(all));
  (void)d;
  return r;
}

inline void add_errors(const EvaluationData& d, const Eigen::MatrixXd& truth, const Eigen::MatrixXd& estimate,
                       std::vector<std::vector<double>>& per_region) {
  for (Index t = 0; t < truth.rows(); ++t)
    for (Index j = 0; j < d.marker_count(); ++j)
      per_region[std::size_t(d.region[std::size_t(j)])].push_back(
          (truth.block<1, 3>(t, 3 * j) - estimate.block<1, 3>(t, 3 * j)).norm());
}

/// Rows of `m` outside block b / inside block b.
inline Eigen::MatrixXd rows_outside(const Eigen::MatrixXd& m, Index b0, Index b1) {
  Eigen::MatrixXd out(m.rows() - (b1 - b0), m.cols());
  out.topRows(b0) = m.topRows(b0);
  out.bottomRows(m.rows() - b1) = m.bottomRows(m.rows() - b1);
  return out;
}

/// Rows [r0, r1) of every marker's displacement reconstructed as sum_k W(j, k) d_{selected[k]}(t)
/// (protocol step 4a), size = [r1 - r0, 3M].
inline Eigen::MatrixXd weighted_estimate(const EvaluationData& d, const std::vector<Index>& selected,
                                         const Eigen::MatrixXd& weights, Index r0, Index r1) {
  const Eigen::MatrixXd x = selected_columns(d.displacement.middleRows(r0, r1 - r0), selected);
  Eigen::MatrixXd est(r1 - r0, 3 * d.marker_count());
  for (Index j = 0; j < d.marker_count(); ++j)
    for (Index a = 0; a < 3; ++a) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(r1 - r0);
      for (Index k = 0; k < weights.cols(); ++k)
        if (weights(j, k) != 0) c += weights(j, k) * x.col(3 * k + a);
      est.col(3 * j + a) = c;
    }
  return est;
}
}  // namespace detail

/// The fitted linear map of protocol step 4b: y = intercept + x B.
struct LinearMap {
  Eigen::MatrixXd coefficients;  // B, size = [3K, 3M]
  Eigen::RowVectorXd intercept;  // size = [3M]
  double lambda = 0;             // the absolute ridge term used
};

/// Fits y = c + x B on rows of `x` (size = [n, p]) and `y` (size = [n, q]) with the relative
/// ridge term (protocol step 4b).
template <typename DX, typename DY>
LinearMap fit_linear_map(const Eigen::MatrixBase<DX>& x, const Eigen::MatrixBase<DY>& y, double ridge) {
  if (x.rows() != y.rows() || x.rows() < 1)
    throw invalid_input("evaluate.fit", "fit_linear_map: x has " + std::to_string(x.rows()) + " rows, y " +
                                            std::to_string(y.rows()));
  const Eigen::RowVectorXd mx = x.colwise().mean(), my = y.colwise().mean();
  const Eigen::MatrixXd xc = x.rowwise() - mx, yc = y.rowwise() - my;
  Eigen::MatrixXd g = xc.transpose() * xc;
  LinearMap f;
  f.lambda = ridge * (g.trace() > 0 ? g.trace() / double(g.rows()) : 1.0);
  g.diagonal().array() += f.lambda;
  f.coefficients = g.ldlt().solve(xc.transpose() * yc);
  f.intercept = my - mx * f.coefficients;
  return f;
}

/// Protocol step 4b and 5 for the layout `selected` (indices into d.markers), frame by frame.
inline ReconstructionReport evaluate_linear(const EvaluationData& d, const std::vector<Index>& selected) {
  detail::check_selection(d, selected);
  const Eigen::MatrixXd x = detail::selected_columns(d.displacement, selected);
  std::vector<std::vector<double>> errors(d.regions.size());
  for (Index b = 0; b < d.protocol.folds; ++b) {
    const Index b0 = d.fold_begin[std::size_t(b)], b1 = d.fold_begin[std::size_t(b + 1)];
    const LinearMap f = fit_linear_map(detail::rows_outside(x, b0, b1), detail::rows_outside(d.displacement, b0, b1),
                                       d.protocol.ridge);
    const Eigen::MatrixXd est = (x.middleRows(b0, b1 - b0) * f.coefficients).rowwise() + f.intercept;
    detail::add_errors(d, d.displacement.middleRows(b0, b1 - b0), est, errors);
  }
  return detail::report_from(d, errors);
}

/// Protocol step 4a and 5: every marker reconstructed as sum_k W(j, k) d_{selected[k]}(t),
/// `weights` size = [M, K] (rows: evaluated markers; columns: the layout in `selected` order).
/// No fitting, so every kept frame is a test frame.
inline ReconstructionReport evaluate_weights(const EvaluationData& d, const std::vector<Index>& selected,
                                             const Eigen::MatrixXd& weights) {
  detail::check_selection(d, selected);
  if (weights.rows() != d.marker_count() || weights.cols() != Index(selected.size()))
    throw invalid_input("evaluate.weights", "weights are [" + std::to_string(weights.rows()) + ", " +
                                                std::to_string(weights.cols()) + "], expected [" +
                                                std::to_string(d.marker_count()) + ", " + std::to_string(selected.size()) + "]");
  std::vector<std::vector<double>> errors(d.regions.size());
  detail::add_errors(d, d.displacement, detail::weighted_estimate(d, selected, weights, 0, d.frame_count()), errors);
  return detail::report_from(d, errors);
}

/// Each evaluated marker's cluster for a layout without clusters: the selected marker it
/// correlates with most (R = d.similarity; ties: the earlier in `selected`); a selected marker
/// is its own. Returns, per marker, a position in `selected`.
inline std::vector<Index> assign_by_correlation(const EvaluationData& d, const std::vector<Index>& selected) {
  detail::check_selection(d, selected);
  std::vector<Index> owner(std::size_t(d.marker_count()), -1);
  for (Index j = 0; j < d.marker_count(); ++j) {
    Index best = 0;
    for (std::size_t k = 0; k < selected.size(); ++k) {
      if (selected[k] == j) {
        best = Index(k);
        break;
      }
      if (d.similarity(j, selected[k]) > d.similarity(j, selected[std::size_t(best)])) best = Index(k);
    }
    owner[std::size_t(j)] = best;
  }
  return owner;
}

/// The influence weights of protocol step 4a: sources = the evaluated markers at rest with
/// their cluster `owner` (a position in `selected` per marker), vertices = the same markers.
/// Returns W, size = [M, K].
template <typename Kernel = WendlandC2>
Eigen::MatrixXd evaluation_influence(const EvaluationData& d, const std::vector<Index>& selected,
                                     const std::vector<Index>& owner, const InfluenceParameters& p = {},
                                     Kernel kernel = {}) {
  detail::check_selection(d, selected);
  if (Index(owner.size()) != d.marker_count())
    throw invalid_input("evaluate.owner", "one cluster per evaluated marker expected, got " + std::to_string(owner.size()));
  InfluenceSources s;
  for (Index k : selected) s.layout.push_back(d.markers[std::size_t(k)]);
  s.positions = d.rest;
  s.owner = owner;
  s.names = d.markers;
  s.reflected.assign(std::size_t(d.marker_count()), false);
  for (Index o : owner)
    if (o < 0 || o >= Index(selected.size()))
      throw invalid_input("evaluate.owner", "cluster " + std::to_string(o) + " outside the layout");
  return Eigen::MatrixXd(compute_influence<Kernel>(s, d.rest, p, std::move(kernel)).weights);
}

// ---- the fast criterion for selection -----------------------------------------------------------

/// Per-block Gram matrices of the displacements, so that the cross-validated squared error of
/// a linear map on any layout needs no pass over the frames (select.hpp).
struct FoldGrams {
  std::vector<Eigen::MatrixXd> gram;  // per block: sum over its rows of d d^T, [3M, 3M]
  std::vector<Eigen::VectorXd> sum;   // per block: sum of d, [3M]
  std::vector<Index> count;           // per block: rows
  Eigen::MatrixXd total_gram;
  Eigen::VectorXd total_sum;
  Index total_count = 0;
  double ridge = 0;
};

inline FoldGrams fold_grams(const EvaluationData& d) {
  FoldGrams g;
  g.ridge = d.protocol.ridge;
  const Index q = d.displacement.cols();
  g.total_gram.setZero(q, q);
  g.total_sum.setZero(q);
  for (Index b = 0; b < d.protocol.folds; ++b) {
    const Index b0 = d.fold_begin[std::size_t(b)], b1 = d.fold_begin[std::size_t(b + 1)];
    const auto rows = d.displacement.middleRows(b0, b1 - b0);
    g.gram.push_back(rows.transpose() * rows);
    g.sum.push_back(rows.colwise().sum().transpose());
    g.count.push_back(b1 - b0);
    g.total_gram += g.gram.back();
    g.total_sum += g.sum.back();
    g.total_count += b1 - b0;
  }
  return g;
}

/// Squared 3D errors (mm^2) on block b of the linear map on the layout `selected` fitted on
/// the other blocks (one term of linear_cv_sse), from the Gram matrices alone.
inline double linear_fold_sse(const FoldGrams& g, const std::vector<Index>& selected, std::size_t b) {
  const Index p = 3 * Index(selected.size());
  std::vector<Index> cols;
  for (Index k : selected)
    for (Index a = 0; a < 3; ++a) cols.push_back(3 * k + a);
  const Eigen::MatrixXd& tg = g.gram[b];
  const Eigen::VectorXd& ts = g.sum[b];
  const double n = double(g.total_count - g.count[b]), nt = double(g.count[b]);
  const Eigen::VectorXd s = g.total_sum - ts;
  Eigen::MatrixXd sxx(p, p), sxy(p, tg.cols()), txx(p, p), txy(p, tg.cols());
  Eigen::VectorXd sx(p), tx(p);
  for (Index i = 0; i < p; ++i) {
    const Index ci = cols[std::size_t(i)];
    for (Index j = 0; j < p; ++j) {
      sxx(i, j) = g.total_gram(ci, cols[std::size_t(j)]) - tg(ci, cols[std::size_t(j)]);
      txx(i, j) = tg(ci, cols[std::size_t(j)]);
    }
    sxy.row(i) = g.total_gram.row(ci) - tg.row(ci);
    txy.row(i) = tg.row(ci);
    sx(i) = s(ci);
    tx(i) = ts(ci);
  }
  const Eigen::VectorXd mx = sx / n, my = s / n;
  Eigen::MatrixXd cxx = sxx - n * mx * mx.transpose();
  const Eigen::MatrixXd cxy = sxy - n * mx * my.transpose();
  const double lambda = g.ridge * (cxx.trace() > 0 ? cxx.trace() / double(p) : 1.0);
  cxx.diagonal().array() += lambda;
  const Eigen::MatrixXd bm = cxx.ldlt().solve(cxy);
  const Eigen::VectorXd c = my - bm.transpose() * mx;
  // sum_t |y - c - B^T x|^2 over the test rows.
  const double sse = tg.trace() - 2 * c.dot(ts) - 2 * bm.cwiseProduct(txy).sum() + nt * c.squaredNorm() +
                     2 * c.dot(bm.transpose() * tx) + bm.cwiseProduct(txx * bm).sum();
  return std::max(sse, 0.0);
}

/// Cross-validated sum of squared 3D errors (mm^2) of the linear map on the layout `selected`
/// (protocol 4b), from the Gram matrices alone; equals the squared errors of evaluate_linear
/// summed (up to rounding). RMSE = sqrt(sse / (N M)).
inline double linear_cv_sse(const FoldGrams& g, const std::vector<Index>& selected) {
  double sse = 0;
  for (std::size_t b = 0; b < g.gram.size(); ++b) sse += linear_fold_sse(g, selected, b);
  return sse;
}

/// The Gram matrices of every block but b: a cross-validation inside the training blocks of
/// fold b (select.hpp's nested evaluation).
inline FoldGrams without_block(const FoldGrams& g, std::size_t b) {
  if (b >= g.gram.size() || g.gram.size() < 3)
    throw invalid_input("evaluate.nested", "a nested cross-validation needs at least 3 blocks and a block in range");
  FoldGrams out;
  out.ridge = g.ridge;
  out.total_gram = g.total_gram - g.gram[b];
  out.total_sum = g.total_sum - g.sum[b];
  out.total_count = g.total_count - g.count[b];
  for (std::size_t c = 0; c < g.gram.size(); ++c)
    if (c != b) {
      out.gram.push_back(g.gram[c]);
      out.sum.push_back(g.sum[c]);
      out.count.push_back(g.count[c]);
    }
  return out;
}

// ---- nested evaluation: every layout chosen without its test block ---------------------------

/// Fold b's training frames (the kept frames outside block b) as an EvaluationData of their
/// own: the same markers, regions and rest pose (frame t_0, the reference of every
/// displacement), the displacement rows outside block b, the similarity recomputed on those
/// rows, and the other blocks as its folds - 1 blocks (so that greedy's inner
/// cross-validation runs on it too). Any method that chooses a layout from an EvaluationData
/// and runs on training_data(d, b) has never seen block b's motion.
inline EvaluationData training_data(const EvaluationData& d, Index b) {
  if (b < 0 || b >= d.protocol.folds || d.protocol.folds < 3)
    throw invalid_input("evaluate.nested", "a nested evaluation needs at least 3 blocks and a block in range, got block " +
                                               std::to_string(b) + " of " + std::to_string(d.protocol.folds));
  const Index b0 = d.fold_begin[std::size_t(b)], b1 = d.fold_begin[std::size_t(b + 1)];
  EvaluationData t;
  t.protocol = d.protocol;
  t.protocol.folds = d.protocol.folds - 1;
  t.markers = d.markers;
  t.capture_index = d.capture_index;
  t.region = d.region;
  t.regions = d.regions;
  t.rest = d.rest;
  t.frames.assign(d.frames.begin(), d.frames.begin() + b0);
  t.frames.insert(t.frames.end(), d.frames.begin() + b1, d.frames.end());
  t.displacement = detail::rows_outside(d.displacement, b0, b1);
  for (Index c = 0; c <= d.protocol.folds; ++c)
    if (c != b + 1) t.fold_begin.push_back(d.fold_begin[std::size_t(c)] - (c > b ? b1 - b0 : 0));
  // PearsonSum of the positions on these rows (a displacement is a position shifted by the
  // rest pose, which no correlation sees).
  RegionSample<double> s;
  s.markers = d.capture_index;
  s.frames = t.frames;
  s.sampled_frames = t.frame_count();
  const Index m = d.marker_count();
  for (Index a = 0; a < 3; ++a) {
    s.axis[std::size_t(a)].resize(t.frame_count(), m);
    for (Index j = 0; j < m; ++j)
      s.axis[std::size_t(a)].col(j) = t.displacement.col(3 * j + a).array() + d.rest(j, a);
  }
  t.similarity = correlation(s);
  return t;
}

/// What a nested evaluation gives: the cross-validated RMSE of the linear map (protocol 4b)
/// with block b's layout chosen without block b, and those layouts.
struct NestedEvaluation {
  double rmse = 0;                          // mm, over every block's test frames and every marker
  std::vector<std::vector<Index>> layouts;  // per block: the layout chosen without it
};

/// The nested linear RMSE: `choose(b)` returns the layout of fold b (indices into d.markers),
/// chosen without block b (typically from training_data(d, b)); the linear map is fitted on
/// the other blocks and tested on b, as in evaluate_linear. `grams` = fold_grams(d), computed
/// when null (pass it to share it across calls).
template <typename Choose>
NestedEvaluation nested_linear(const EvaluationData& d, Choose&& choose, const FoldGrams* grams = nullptr) {
  FoldGrams own;
  if (!grams) {
    own = fold_grams(d);
    grams = &own;
  }
  NestedEvaluation r;
  double sse = 0;
  for (Index b = 0; b < d.protocol.folds; ++b) {
    r.layouts.push_back(choose(b));
    detail::check_selection(d, r.layouts.back());
    sse += linear_fold_sse(*grams, r.layouts.back(), std::size_t(b));
  }
  r.rmse = std::sqrt(sse / double(grams->total_count * d.marker_count()));
  return r;
}

/// A layout with its clusters: `owner` gives each evaluated marker a position in `selected`
/// (the seed layout's own clusters, or assign_by_correlation).
struct ClusteredLayout {
  std::vector<Index> selected;
  std::vector<Index> owner;
};

/// The nested influence RMSE (protocol 4a): `choose(b)` returns fold b's ClusteredLayout,
/// chosen without block b (clusters by training_data(d, b)'s correlation); its influence
/// weights (evaluation_influence, at the shared rest pose) reconstruct block b's frames. The
/// influence mapping fits nothing, so only the choice of markers and clusters is held out.
template <typename Choose, typename Kernel = WendlandC2>
NestedEvaluation nested_influence(const EvaluationData& d, Choose&& choose, const InfluenceParameters& p = {},
                                  Kernel kernel = {}) {
  NestedEvaluation r;
  double sse = 0;
  for (Index b = 0; b < d.protocol.folds; ++b) {
    const ClusteredLayout l = choose(b);
    const Eigen::MatrixXd w = evaluation_influence(d, l.selected, l.owner, p, kernel);
    const Index b0 = d.fold_begin[std::size_t(b)], b1 = d.fold_begin[std::size_t(b + 1)];
    sse += (d.displacement.middleRows(b0, b1 - b0) - detail::weighted_estimate(d, l.selected, w, b0, b1)).squaredNorm();
    r.layouts.push_back(l.selected);
  }
  r.rmse = std::sqrt(sse / double(d.frame_count() * d.marker_count()));
  return r;
}

}  // namespace optimark
