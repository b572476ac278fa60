// The rows of an evaluation (compare/evaluation.hpp) as JSON: the "results" and "recommended"
// arrays of `optimark evaluate --json`, which the CLI and the Python module both write through
// here. Needs nlohmann/json (Debian: nlohmann-json3-dev); not included by optimark.hpp.
//
// A row: {"method", "count", "requested", "markers", "rmse_mm", "rmse_mm_influence",
//         "mean_mm", "p95_mm", "max_mm", "influence": {rmse_mm, mean_mm, p95_mm, max_mm},
//         "per_region": [{"region", "rmse_mm", "rmse_mm_influence", "p95_mm", "max_mm"}],
//         then what the method reports of its choice (details, flags, "note"), random's draw
//         statistics, the constraints of the methods that honour them, and with nested
//         "rmse_mm_nested", "rmse_mm_influence_nested", "rmse_mm_nested_per_block", "nested_layouts"}.
// This shape is a contract: fields may be added, never renamed or removed.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../compare/evaluation.hpp"
#include "../types.hpp"

namespace optimark {
namespace io {

/// Error statistics as {"rmse_mm", "mean_mm", "p95_mm", "max_mm"}.
inline nlohmann::ordered_json error_stats_to_json(const ErrorStats& s) {
  return {{"rmse_mm", s.rmse_mm}, {"mean_mm", s.mean_mm}, {"p95_mm", s.p95_mm}, {"max_mm", s.max_mm}};
}

/// One row of `run` (prepared as `d`; `seed` = the random draws' first seed) as JSON.
/// `target`: the fields of an error-target search (an object), added to its row (requested 0).
inline nlohmann::ordered_json method_row_to_json(const MethodRow& r, const EvaluationRun& run, const EvaluationData& d,
                                                 std::uint64_t seed,
                                                 const nlohmann::ordered_json& target = nlohmann::ordered_json()) {
  using json = nlohmann::ordered_json;
  const auto names_of = [&](const std::vector<Index>& markers) {
    json names = json::array();
    for (Index s : markers) names.push_back(d.markers[std::size_t(s)]);
    return names;
  };
  json per_region = json::array();
  for (std::size_t g = 0; g < d.regions.size(); ++g)
    per_region.push_back({{"region", d.regions[g]},
                          {"rmse_mm", r.linear.per_region[g].rmse_mm},
                          {"rmse_mm_influence", r.influence.per_region[g].rmse_mm},
                          {"p95_mm", r.linear.per_region[g].p95_mm},
                          {"max_mm", r.linear.per_region[g].max_mm}});
  json row = {{"method", r.method},
              {"count", Index(r.layout.selected.size())},
              {"requested", r.requested},
              {"markers", names_of(r.layout.selected)},
              {"rmse_mm", r.linear.overall.rmse_mm},
              {"rmse_mm_influence", r.influence.overall.rmse_mm},
              {"mean_mm", r.linear.overall.mean_mm},
              {"p95_mm", r.linear.overall.p95_mm},
              {"max_mm", r.linear.overall.max_mm},
              {"influence", error_stats_to_json(r.influence.overall)},
              {"per_region", per_region}};
  // What the method reports of its choice, then what the comparison adds.
  for (const auto& [key, value] : r.layout.details) row[key] = value;
  for (const auto& [key, value] : r.layout.flags) row[key] = value;
  if (!r.layout.note.empty()) row["note"] = r.layout.note;
  if (r.method == "random")
    row.update({{"draws", r.draws},
                {"seed", seed},
                {"statistic", "every statistic (per region too) is the mean over the draws; markers = the first draw's"},
                {"rmse_mm_sd", r.rmse_sd},
                {"rmse_mm_influence_sd", r.rmse_influence_sd},
                {"rmse_mm_draws", r.rmse_draws}});
  if (r.method == "greedy") row["symmetric"] = run.settings.greedy.symmetric;
  if (r.honours_constraints)
    row.update({{"symmetric", run.constraints.symmetric},
                {"one_per_region", run.constraints.one_per_region},
                {"fixed", run.constraints.fixed_names},
                {"forbidden", run.constraints.forbidden_names}});
  if (r.honours_constraints && run.constraints.min_spacing_mm > 0) row["min_spacing_mm"] = run.constraints.min_spacing_mm;
  if (r.requested == 0 && target.is_object()) row.update(target);
  if (r.nested_rmse >= 0) {
    json layouts = json::array();
    for (const auto& l : r.nested_layouts) layouts.push_back(names_of(l));
    row["rmse_mm_nested"] = r.nested_rmse;
    row["rmse_mm_influence_nested"] = r.nested_rmse_influence;
    row["rmse_mm_nested_per_block"] = r.nested_block_rmse;
    if (r.method != "random") row["nested_layouts"] = layouts;
  }
  return row;
}

/// Every row of `run`, in order.
inline nlohmann::ordered_json evaluation_rows_to_json(const EvaluationRun& run, const EvaluationData& d,
                                                      std::uint64_t seed,
                                                      const nlohmann::ordered_json& target = nlohmann::ordered_json()) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const MethodRow& r : run.rows) rows.push_back(method_row_to_json(r, run, d, seed, target));
  return rows;
}

/// The recommendation per K: [{"K", "method", "rmse_mm_nested"}].
inline nlohmann::ordered_json recommendations_to_json(const std::vector<Recommendation>& recommended) {
  nlohmann::ordered_json rec = nlohmann::ordered_json::array();
  for (const auto& r : recommended) rec.push_back({{"K", r.k}, {"method", r.method}, {"rmse_mm_nested", r.rmse_mm_nested}});
  return rec;
}

}  // namespace io
}  // namespace optimark
