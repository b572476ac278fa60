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

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../compare/evaluation.hpp"
#include "../eval/by_input.hpp"
#include "../version.hpp"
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


/// One capture of several (eval/by_input.hpp) as the JSON outputs list it: source, frames,
/// frames_sampled, frames_used, rest_frame, frame_rate (with a low-rank form its rank and
/// variance_kept), "markers_dropped" when it was pooled on the markers common to every capture
/// (`pooled_markers`, PoolOptions::common_markers) and had others, then its preprocessing
/// report's sections.
inline nlohmann::ordered_json input_to_json(const InputStatistics& s, const std::vector<std::string>& pooled_markers = {}) {
  using json = nlohmann::ordered_json;
  json e = {{"source", s.source},
            {"frames", s.frames_read},
            {"frames_sampled", s.sampled_frames},
            {"frames_used", s.frame_count()},
            {"rest_frame", s.frames.empty() ? Index(-1) : s.frames.front()},
            {"frame_rate", s.frame_rate}};
  if (!pooled_markers.empty()) {  // pooled on the common markers: what this capture had beyond them
    const NameIndex pooled(pooled_markers);
    json dropped = json::array();
    for (const std::string& name : s.markers)
      if (pooled.find(name) < 0) dropped.push_back(name);
    if (!dropped.empty()) e["markers_dropped"] = dropped;
  }
  if (s.rank() > 0) {  // low_rank(): what the form kept
    e["rank"] = s.rank();
    e["variance_kept"] = s.variance_kept;
  }
  if (!s.preprocessing.empty()) {
    const json report = json::parse(s.preprocessing);  // (items() of a temporary would dangle)
    for (const auto& item : report.items()) e[item.key()] = item.value();
  }
  return e;
}

/// "inputs: A.c3d, B.c3d, C.c3d" (the files' names), then "; " and `extra` when given: the credit
/// line of several captures.
inline std::string inputs_credit(const std::vector<std::string>& sources, const std::string& extra = {}) {
  std::string names;
  for (const auto& f : sources) names += (names.empty() ? "" : ", ") + std::filesystem::path(f).filename().string();
  return "inputs: " + names + (extra.empty() ? "" : "; " + extra);
}

/// What the inner cross-validations of a leave-one-capture-out evaluation of `captures`
/// captures hold out, in words (the JSON's protocol.inner_folds). A fold trains on the other
/// captures: greedy's blocks are those captures (with one, its frames cut into
/// single_capture_inner_folds contiguous blocks, nested.hpp), and optimized holds out one of them
/// at a time when they are at least 3, else cuts their frames into its 5 contiguous blocks.
inline std::string by_input_inner_folds(Index captures) {
  const std::string n = std::to_string(captures - 1);
  if (captures >= 4)
    return "each fold's " + n + " training captures: greedy's blocks and optimized's inner folds are those captures, "
           "one held out at a time";
  if (captures == 3)
    return "each fold's 2 training captures: greedy's blocks are those captures; optimized cuts their frames into 5 "
           "contiguous blocks (it holds out whole captures from 3 training captures)";
  return "each fold trains on the other capture alone: its frames cut into " + std::to_string(single_capture_inner_folds) +
         " contiguous blocks for greedy's and optimized's inner cross-validation";
}

/// A leave-one-capture-out evaluation (eval/by_input.hpp) as the JSON document of
/// `optimark evaluate --inputs ... --folds by-input --json` and of optimark.archive.evaluate:
/// {"optimark_version", "inputs": [per capture: source, frames, frames_sampled, frames_used,
/// rest_frame, frame_rate, then its preprocessing report], "credit", "protocol", "results",
/// "recommended"}. Each row also gets "rmse_mm_nested_per_input": [{"input", "rmse_mm"}], its
/// held-out RMSE on each capture (the pooled one is "rmse_mm_nested").
inline nlohmann::ordered_json by_input_evaluation_json(const std::vector<InputStatistics>& inputs,
                                                       const EvaluationData& d, const EvaluationRun& run,
                                                       const EvaluationRequest& q, const std::string& credit) {
  using json = nlohmann::ordered_json;
  json j;
  j["optimark_version"] = version_string;
  json in = json::array();
  for (const InputStatistics& s : inputs) in.push_back(input_to_json(s, d.markers));
  j["inputs"] = in;
  j["credit"] = credit;
  j["protocol"] = {
      {"folds", "by-input"},
      {"inputs", Index(inputs.size())},
      {"frames", "per capture: every " + std::to_string(d.protocol.stride) + "-th frame; frames where any evaluated "
                 "marker is missing dropped; its first kept frame is its rest pose; its own gap filling and "
                 "stabilisation before that"},
      {"stride", d.protocol.stride},
      {"frames_used", d.frame_count()},
      {"markers_evaluated", d.marker_count()},
      {"markers", d.markers},
      {"regions", d.regions},
      {"split", "leave one capture out: each capture is a block, tested once, with the layout chosen and the map "
                "fitted on the other captures"},
      {"inner_folds", by_input_inner_folds(Index(inputs.size()))},
      {"displacements", "each capture's positions minus its own rest pose; the methods see the first capture's rest "
                        "pose plus each capture's displacements (one stencil on the first capture's face)"},
      {"reconstruction_linear",
       "least squares with intercept and ridge, per output coordinate over all 3K layout coordinates"},
      {"ridge_relative", d.protocol.ridge},
      {"ridge_definition", "lambda = ridge_relative * trace(Xc^T Xc) / (3K), Xc the centred training inputs"},
      {"error", "3D Euclidean distance (mm) between true and reconstructed displacement from the capture's rest "
                "frame, over every frame of the held-out capture and every evaluated marker"},
      {"selection", "rmse_mm_nested (the honest number): the layout chosen again without the held-out capture, on the "
                    "other captures alone; optimized's inner cross-validation holds out one training capture at a "
                    "time when it has at least 3, else 5 contiguous blocks of its training frames; rmse_mm: the "
                    "layout chosen on every capture, only the map held out"},
      {"recommended", "per K, the method of lowest rmse_mm_nested (with --fixed/--forbidden/--min-spacing: among the "
                      "methods that honour them: optimized, variance)"}};
  json rows = evaluation_rows_to_json(run, d, q.seed);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const MethodRow& r = run.rows[i];
    json per = json::array();
    for (std::size_t c = 0; c < r.nested_block_rmse.size() && c < d.inputs.size(); ++c)
      per.push_back({{"input", d.inputs[c]}, {"rmse_mm", r.nested_block_rmse[c]}});
    if (r.nested_rmse >= 0) rows[i]["rmse_mm_nested_per_input"] = per;
  }
  j["results"] = rows;
  j["recommended"] = recommendations_to_json(run.recommended);
  return j;
}

// ---- layouts between processes (the archive's tasks) -------------------------------------------

/// A ClusteredLayout as JSON, every number exact (doubles as C99 hexadecimal floats), for a
/// choice made in one process and turned into rows in another (python/optimark/archive.py).
inline nlohmann::ordered_json clustered_layout_to_json(const ClusteredLayout& l) {
  using json = nlohmann::ordered_json;
  json details = json::array(), flags = json::array();
  for (const auto& [key, value] : l.details) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%a", value);
    details.push_back({key, buf});
  }
  for (const auto& [key, value] : l.flags) flags.push_back({key, value});
  return {{"selected", l.selected}, {"owner", l.owner}, {"details", details}, {"flags", flags}, {"note", l.note}};
}

/// clustered_layout_to_json's inverse. Throws invalid_input "archive.layout" on another shape.
inline ClusteredLayout clustered_layout_from_json(const nlohmann::ordered_json& j) {
  try {
    ClusteredLayout l;
    l.selected = j.at("selected").get<std::vector<Index>>();
    l.owner = j.at("owner").get<std::vector<Index>>();
    for (const auto& e : j.at("details")) {
      const std::string hex = e.at(1).get<std::string>();
      char* end = nullptr;
      const double v = std::strtod(hex.c_str(), &end);
      if (end != hex.c_str() + hex.size()) throw invalid_input("archive.layout", "a detail is not a number: " + hex);
      l.details.emplace_back(e.at(0).get<std::string>(), v);
    }
    for (const auto& e : j.at("flags")) l.flags.emplace_back(e.at(0).get<std::string>(), e.at(1).get<bool>());
    l.note = j.at("note").get<std::string>();
    return l;
  } catch (const nlohmann::json::exception& e) {
    throw invalid_input("archive.layout", std::string("not a layout: ") + e.what());
  }
}

}  // namespace io
}  // namespace optimark
