// Evaluation protocol step 5: error statistics of a reconstruction (RMSE, mean, 95th
// percentile, max; overall and per region), and the helpers every reconstruction shares.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "protocol.hpp"

namespace optimark {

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
  // The order statistics p95 needs, without sorting (a sort was 44 % of `evaluate`'s time):
  // the lo-th smallest by nth_element, the next one the least of those above it.
  const double pos = 0.95 * double(errors.size() - 1);
  const std::size_t lo = std::size_t(pos);
  std::nth_element(errors.begin(), errors.begin() + std::ptrdiff_t(lo), errors.end());
  const double at_lo = errors[lo];
  const double at_hi = lo + 1 < errors.size() ? *std::min_element(errors.begin() + std::ptrdiff_t(lo + 1), errors.end()) : at_lo;
  s.p95_mm = at_lo + (pos - double(lo)) * (at_hi - at_lo);
  s.rmse_mm = std::sqrt(sum2 / double(errors.size()));
  s.mean_mm = sum / double(errors.size());
  s.max_mm = lo + 1 < errors.size() ? *std::max_element(errors.begin() + std::ptrdiff_t(lo + 1), errors.end()) : at_lo;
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

/// Per region, room for the errors of `frames` frames of its markers (add_errors fills it): a
/// vector grown by doubling was copied ~20 times over at 35,709 markers x 67 frames.
inline std::vector<std::vector<double>> region_errors(const EvaluationData& d, Index frames) {
  std::vector<std::vector<double>> per_region(d.regions.size());
  std::vector<std::size_t> count(d.regions.size(), 0);
  for (Index j = 0; j < d.marker_count(); ++j) ++count[std::size_t(d.region[std::size_t(j)])];
  for (std::size_t r = 0; r < per_region.size(); ++r) per_region[r].reserve(count[r] * std::size_t(frames));
  return per_region;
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
}  // namespace detail

}  // namespace optimark
