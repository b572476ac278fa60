// Evaluation protocol step 4a: the paper's direct mapping. Every marker is reconstructed from
// the layout markers through the influence weights of rig/influence.hpp (no fitting).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../rig/influence.hpp"
#include "../types.hpp"
#include "protocol.hpp"
#include "statistics.hpp"

namespace optimark {

namespace detail {
/// Rows [r0, r1) of every marker's displacement reconstructed as sum_k W(j, k) d_{selected[k]}(t)
/// (protocol step 4a), size = [r1 - r0, 3M].
inline Eigen::MatrixXd weighted_estimate(const EvaluationData& d, const std::vector<Index>& selected,
                                         const Eigen::MatrixXd& weights, Index r0, Index r1) {
  const Eigen::MatrixXd x = selected_columns(d.displacement.middleRows(r0, r1 - r0), selected);
  Eigen::MatrixXd est = Eigen::MatrixXd::Zero(r1 - r0, 3 * d.marker_count());
  for (Index j = 0; j < d.marker_count(); ++j)
    for (Index k = 0; k < weights.cols(); ++k)
      if (weights(j, k) != 0)
        for (Index a = 0; a < 3; ++a) est.col(3 * j + a) += weights(j, k) * x.col(3 * k + a);
  return est;
}
}  // namespace detail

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
  std::vector<std::vector<double>> errors = detail::region_errors(d, d.frame_count());
  detail::add_errors(d, d.displacement, detail::weighted_estimate(d, selected, weights, 0, d.frame_count()), errors);
  return detail::report_from(d, errors);
}

/// Each evaluated marker's cluster for a layout without clusters: the selected marker it
/// correlates with most (R = d.similarity; ties: the earlier in `selected`); a selected marker
/// is its own. Returns, per marker, a position in `selected`. Reads the layout's K columns of R
/// only (similarity_columns), so it runs in either form.
inline std::vector<Index> assign_by_correlation(const EvaluationData& d, const std::vector<Index>& selected) {
  detail::check_selection(d, selected);
  std::vector<Index> owner(std::size_t(d.marker_count()), -1);
  const Eigen::MatrixXd r = similarity_columns(d, selected);  // [M, K]: only the layout's columns
  for (Index j = 0; j < d.marker_count(); ++j) {
    Index best = 0;
    for (std::size_t k = 0; k < selected.size(); ++k) {
      if (selected[k] == j) {
        best = Index(k);
        break;
      }
      if (r(j, Index(k)) > r(j, best)) best = Index(k);
    }
    owner[std::size_t(j)] = best;
  }
  return owner;
}

namespace detail {
/// The sources of protocol step 4a: the evaluated markers at rest, each in cluster owner[j].
inline InfluenceSources evaluation_sources(const EvaluationData& d, const std::vector<Index>& selected,
                                           const std::vector<Index>& owner) {
  InfluenceSources s;
  for (Index k : selected) s.layout.push_back(d.markers[std::size_t(k)]);
  s.positions = d.rest;
  s.owner = owner;
  s.names = d.markers;
  s.reflected.assign(std::size_t(d.marker_count()), false);
  return s;
}
}  // namespace detail

/// The radius evaluation_influence uses by default: InfluenceParameters' default over the
/// evaluated markers at rest, the same for every layout of `d`. A comparison computes it once
/// and passes it on (at 35,709 markers it is a nearest-neighbour search over all of them).
inline double evaluation_influence_radius(const EvaluationData& d) {
  return default_influence_radius(detail::evaluation_sources(d, {}, {}));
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
  InfluenceSources s = detail::evaluation_sources(d, selected, owner);
  for (Index o : owner)
    if (o < 0 || o >= Index(selected.size()))
      throw invalid_input("evaluate.owner", "cluster " + std::to_string(o) + " outside the layout");
  return Eigen::MatrixXd(compute_influence<Kernel>(s, d.rest, p, std::move(kernel)).weights);
}

}  // namespace optimark
