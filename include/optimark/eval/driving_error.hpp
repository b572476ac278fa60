// Every driving model judged by the evaluation protocol: the held-out error of the rigs
// (rig/fit_rig.hpp) that a layout can drive, beside one another and with the edge error.
//
// For a layout `selected` (indices into d.markers) and its clusters `owner` (a position in
// `selected` per evaluated marker, as evaluation_influence takes), each model reconstructs every
// evaluated marker's displacement on each of the protocol's blocks (d.fold_begin: the
// contiguous blocks, or one capture each under --folds by-input):
//   - influence: the paper's weights (protocol step 4a), nothing fitted;
//   - linear: fit_linear_map on the other blocks at the protocol's ridge (step 4b, dense form);
//   - sparse: each marker regressed on at most `max_markers` layout markers chosen for it by
//     forward selection on the other blocks (rig/fit_sparse.hpp), at the protocol's ridge.
// evaluate_driving_models_nested is the same with block b driven by the layout chosen without it
// (--nested, --folds by-input): then neither the markers nor the rig saw the frames reconstructed.
// The errors are step 5's (3D distance: RMSE, mean, p95, max, overall and per region) plus the
// edge RMSE (rig/edges.hpp) over each marker's `neighbours` nearest at rest (default 6). The
// ridge is the protocol's, not a rig's own search, so that linear here is evaluate_linear's
// error in the dense form (tested).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../rig/edges.hpp"
#include "../rig/fit_rig.hpp"
#include "../types.hpp"
#include "influence_error.hpp"
#include "linear_map.hpp"
#include "nested.hpp"
#include "protocol.hpp"
#include "statistics.hpp"

namespace optimark {

/// One driving model's held-out error.
struct DrivingReport {
  std::string model;                // "influence", "linear" or "sparse"
  ReconstructionReport reconstruction;
  double edge_rmse_mm = std::numeric_limits<double>::quiet_NaN();
  Index edges = 0;
};

struct DrivingEvaluation {
  /// The models, in this order. default = influence, linear, sparse.
  std::vector<std::string> models = {"influence", "linear", "sparse"};
  /// sparse: at most this many layout markers per evaluated marker (>= 1). default = 8.
  Index max_markers = 8;
  /// Edges: each marker's this many nearest at rest (>= 1). default = 6.
  Index neighbours = 6;
  /// influence: the weights' parameters. default = the evaluation's (rig/influence.hpp defaults).
  InfluenceParameters influence;
  /// sparse: markers fitted on this many threads (the numbers do not depend on it). default = 1.
  int threads = 1;
};

namespace detail {

/// The models of `e` on every block b of d, block b driven by the layout layout_of(b) (a
/// ClusteredLayout: its markers and clusters); the fitted models are fitted on the other blocks.
template <typename LayoutOf>
std::vector<DrivingReport> driving_reports(const EvaluationData& d, LayoutOf&& layout_of, const DrivingEvaluation& e,
                                           std::vector<Edge> edges) {
  if (e.max_markers < 1)
    throw invalid_input("evaluate.max_markers", "at most P markers per vertex: P must be >= 1, got " +
                                                    std::to_string(e.max_markers));
  for (const std::string& m : e.models)
    if (m != "influence" && m != "linear" && m != "sparse")
      throw invalid_input("evaluate.model", "driving models are influence, linear and sparse, got '" + m + "'");
  if (edges.empty()) edges = neighbour_edges(d.rest, e.neighbours);
  const Index n = d.frame_count(), blocks = Index(d.fold_begin.size()) - 1;
  std::vector<Index> all(static_cast<std::size_t>(d.marker_count()));
  for (Index j = 0; j < d.marker_count(); ++j) all[std::size_t(j)] = j;
  std::vector<DrivingReport> out;
  for (const std::string& model : e.models) {
    DrivingReport r;
    r.model = model;
    r.edges = Index(edges.size());
    std::vector<std::vector<double>> errors = region_errors(d, n);
    double edge_sse = 0;
    const ClusteredLayout* last = nullptr;  // one layout for every block (the plain form): set up once
    Eigen::MatrixXd weights, x;
    for (Index b = 0; b < blocks; ++b) {
      const Index b0 = d.fold_begin[std::size_t(b)], b1 = d.fold_begin[std::size_t(b + 1)];
      if (b1 <= b0) continue;
      const ClusteredLayout& l = layout_of(b);
      if (&l != last) {
        check_selection(d, l.selected);
        if (model == "influence") weights = evaluation_influence(d, l.selected, l.owner, e.influence);
        else x = selected_columns(d.displacement, l.selected);
        last = &l;
      }
      const Eigen::MatrixXd truth = d.displacement.middleRows(b0, b1 - b0);
      Eigen::MatrixXd est;
      if (model == "influence") {
        est = weighted_estimate(d, l.selected, weights, b0, b1);
      } else {
        if (model == "linear") {
          const LinearMap f =
              fit_linear_map(rows_outside(x, b0, b1), rows_outside(d.displacement, b0, b1), d.protocol.ridge);
          est = (x.middleRows(b0, b1 - b0) * f.coefficients).rowwise() + f.intercept;
        } else {
          est = fit_sparse_vertices(rows_outside(x, b0, b1), rows_outside(d.displacement, b0, b1), all,
                                    d.protocol.ridge, e.max_markers, e.threads)
                    .predict(x.middleRows(b0, b1 - b0));
        }
      }
      add_errors(d, truth, est, errors);
      edge_sse += edge_squared_error(truth, est, edges);
    }
    r.reconstruction = report_from(d, errors);
    if (!edges.empty() && n > 0) r.edge_rmse_mm = std::sqrt(edge_sse / (double(edges.size()) * double(n)));
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace detail

/// The held-out error of every model of `e` for the layout `selected` with clusters `owner`
/// (see the top), in e.models order: the layout chosen on all frames, only the rigs held out.
/// Edges: pass `edges` to reuse them across layouts (empty: computed here).
inline std::vector<DrivingReport> evaluate_driving_models(const EvaluationData& d, const std::vector<Index>& selected,
                                                          const std::vector<Index>& owner,
                                                          const DrivingEvaluation& e = {},
                                                          std::vector<Edge> edges = {}) {
  ClusteredLayout l;
  l.selected = selected;
  l.owner = owner;
  return detail::driving_reports(d, [&](Index) -> const ClusteredLayout& { return l; }, e, std::move(edges));
}

/// The nested form (protocol --nested, and --folds by-input): block b is driven by the layout
/// chosen without it, layouts[b] with its clusters owners[b] (MethodRow::nested_layouts and
/// nested_owners), and each rig is fitted on the other blocks, so that neither the markers nor
/// the rig has seen the frames it reconstructs.
inline std::vector<DrivingReport> evaluate_driving_models_nested(const EvaluationData& d,
                                                                 const std::vector<std::vector<Index>>& layouts,
                                                                 const std::vector<std::vector<Index>>& owners,
                                                                 const DrivingEvaluation& e = {},
                                                                 std::vector<Edge> edges = {}) {
  const std::size_t blocks = d.fold_begin.size() - 1;
  if (layouts.size() != blocks || owners.size() != blocks)
    throw invalid_input("evaluate.nested_layouts", "the nested driving models need one layout and its clusters per "
                                                   "block: " + std::to_string(blocks) + " blocks, " +
                                                   std::to_string(layouts.size()) + " layouts and " +
                                                   std::to_string(owners.size()) + " cluster sets");
  std::vector<ClusteredLayout> per(blocks);
  for (std::size_t b = 0; b < blocks; ++b) {
    per[b].selected = layouts[b];
    per[b].owner = owners[b];
  }
  return detail::driving_reports(d, [&](Index b) -> const ClusteredLayout& { return per[std::size_t(b)]; }, e,
                                 std::move(edges));
}

}  // namespace optimark
