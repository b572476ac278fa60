// The evaluate page: choose a method and K from the lists, see each marker's held-out error
// (eval/marker_error.hpp) as colour on the moving face, with a legend in mm, beside the
// RMSE-against-K chart (svg/eval_svg.hpp, inlined); with --driving-models, the row's driving
// rigs' held-out errors in a table under it.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../eval/protocol.hpp"
#include "../types.hpp"
#include "page.hpp"

namespace optimark {
namespace html {

/// One row of the evaluation as the page shows it.
/// A driving rig's held-out error for a row (evaluate --driving-models, eval/driving_error.hpp).
struct DrivingError {
  std::string model;  // influence, linear, sparse
  double rmse_mm = 0, p95_mm = 0, max_mm = 0;
  double edge_rmse_mm = 0;  // NaN: no edges
};

struct EvaluatedRow {
  std::string method;
  Index k = 0;
  double rmse_mm = 0;              // the row's pooled held-out RMSE (nested when the evaluation is)
  std::vector<Index> layout;       // indices into EvaluationData::markers: the layout drawn
  Eigen::VectorXd marker_rmse_mm;  // size = [M]: each evaluated marker's held-out RMSE
  std::vector<DrivingError> driving;  // the rigs' errors, shown with the row; default = none
};

struct EvaluatePageOptions : PageOptions {
  std::string chart_svg;    // the RMSE-against-K chart (eval_svg), drawn beside the face
  std::string error_label;  // e.g. "nested held-out RMSE"; default "held-out RMSE"
  std::vector<std::string> summary;  // lines under the title (frames, blocks, ...)
  std::string initial_method;        // the row shown first (with initial_k); default: the first row
  Index initial_k = 0;
};

/// The page of `rows`, evaluated on `d` (prepared from `capture`).
inline Page evaluate_page(const Capture& capture, const EvaluationData& d, const std::vector<EvaluatedRow>& rows,
                          const EvaluatePageOptions& options = {}) {
  if (rows.empty()) throw invalid_input("html.no_rows", "the evaluate page needs at least one evaluated row");
  Page page;
  page.kind = "evaluate";
  page.title = options.title.empty() ? "optimark evaluate" : options.title;
  page.data["kind"] = "evaluate";
  add_capture(page, capture, nullptr, options);
  json region = page.data["markers"]["region"], regions = json::array();
  std::vector<Index> count(d.regions.size(), 0);
  for (Index j = 0; j < d.marker_count(); ++j) {
    region[std::size_t(d.capture_index[std::size_t(j)])] = d.region[std::size_t(j)];
    ++count[std::size_t(d.region[std::size_t(j)])];
  }
  for (std::size_t r = 0; r < d.regions.size(); ++r) regions.push_back({{"name", d.regions[r]}, {"markers", count[r]}});
  page.data["markers"]["region"] = region;
  page.data["regions"] = regions;
  json summary = json::array();
  summary.push_back(std::to_string(d.marker_count()) + " markers evaluated in " + std::to_string(d.regions.size()) +
                    " region(s)");
  for (const auto& s : options.summary) summary.push_back(s);
  page.data["summary"] = summary;

  // The colour scale: the 98th percentile of every row's marker errors, so that one marker far
  // off does not wash out the rest (the legend's top reads ">=").
  std::vector<double> all;
  json out = json::array();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const EvaluatedRow& r = rows[i];
    if (r.marker_rmse_mm.size() != d.marker_count())
      throw invalid_input("html.marker_errors", "row " + r.method + " K = " + std::to_string(r.k) + " has " +
                                                    std::to_string(r.marker_rmse_mm.size()) + " marker errors for " +
                                                    std::to_string(d.marker_count()) + " markers");
    std::vector<float> e(std::size_t(d.marker_count()));
    for (Index j = 0; j < d.marker_count(); ++j) {
      e[std::size_t(j)] = float(r.marker_rmse_mm(j));
      all.push_back(r.marker_rmse_mm(j));
    }
    json layout = json::array();
    for (Index j : r.layout) layout.push_back(d.capture_index[std::size_t(j)]);
    out.push_back({{"method", r.method}, {"K", r.k}, {"rmse_mm", r.rmse_mm}, {"layout", layout}});
    if (!r.driving.empty()) {
      json rigs = json::array();
      for (const DrivingError& m : r.driving) {
        json one = {{"model", m.model}, {"rmse_mm", m.rmse_mm}, {"p95_mm", m.p95_mm}, {"max_mm", m.max_mm}};
        if (std::isfinite(m.edge_rmse_mm)) one["edge_rmse_mm"] = m.edge_rmse_mm;  // JSON has no NaN
        rigs.push_back(std::move(one));
      }
      out.back()["driving"] = std::move(rigs);
    }
    page.blocks.emplace_back("optimark-error-" + std::to_string(i), little_endian_base64(e));
  }
  std::sort(all.begin(), all.end());
  const double top = all.empty() ? 1.0 : std::max(1e-9, all[std::min(all.size() - 1, std::size_t(0.98 * double(all.size())))]);
  std::size_t first = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].method == options.initial_method && rows[i].k == options.initial_k) first = i;
  page.data["layout"]["markers"] = out[first]["layout"];
  page.data["evaluation"] = {{"rows", out},
                             {"markers", d.capture_index},
                             {"scale_mm", top},
                             {"error_label", options.error_label.empty() ? "held-out RMSE" : options.error_label},
                             {"chart_svg", options.chart_svg},
                             {"initial", {{"method", rows[first].method}, {"K", rows[first].k}}}};
  return page;
}

}  // namespace html
}  // namespace optimark
