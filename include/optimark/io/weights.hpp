// Influence weights in and out, and the clusters of a layout report.
//
//   CSV  (for any tool):      header "vertex,marker,weight", one row per non-zero weight,
//                             vertex 0-based, marker = layout marker name, weight %.10g;
//                             rows by vertex, then by layout order.
//   JSON (for rigging scripts): {"optimark_version", "kernel", "radius_mm", "max_influences",
//                             "fallback_vertices", "markers": [names], "vertices": V,
//                             "weights": [[[k, w], ...] per vertex]} with k an index into
//                             "markers".
// Reading checks what drive() relies on: every vertex 0..V-1 present, weights finite and
// non-negative, each vertex's weights summing to 1 within 1e-6; parse_error "weights.*" with
// the line (CSV) otherwise.
//
// Needs nlohmann/json (through io/json.hpp).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../rig/influence.hpp"
#include "../version.hpp"
#include "detail/file_io.hpp"
#include "detail/text.hpp"
#include "json.hpp"

namespace optimark {
namespace io {

/// The clusters of a layout report, in its "layout" order (twins take their original's
/// cluster and region rest frame). Throws parse_error "layout_json.cluster" when a layout
/// marker has no cluster or a twin mirrors an unknown marker.
inline std::vector<LayoutCluster> layout_clusters(const LayoutReport& report, const std::string& name = "<layout>") {
  std::vector<LayoutCluster> out;
  for (const LayoutReport::Marker& m : report.layout) {
    const std::string& of = m.mirror_of.empty() ? m.name : m.mirror_of;
    bool found = false;
    LayoutCluster lc;
    for (const LayoutReport::Region& r : report.regions)
      for (const LayoutReport::Cluster& c : r.clusters)
        if (!found && c.representative == of) {
          lc = LayoutCluster{of, r.name, c.members, r.rest_frame, ""};
          found = true;
        }
    if (!found)
      throw parse_error("layout_json.cluster", name, "",
                        m.mirror_of.empty() ? "layout marker '" + m.name + "' represents no cluster in \"regions\""
                                            : "twin '" + m.name + "' mirrors '" + m.mirror_of +
                                                  "', which represents no cluster in \"regions\"");
    lc.marker = m.name;
    lc.mirror_of = m.mirror_of;
    out.push_back(std::move(lc));
  }
  if (out.empty()) throw parse_error("layout_json.cluster", name, "", "the layout has no marker");
  return out;
}

/// The CSV text of `w` (see the top of this header).
inline std::string format_weights_csv(const InfluenceWeights& w) {
  std::string out = "vertex,marker,weight\n";
  char buf[64];
  for (Index v = 0; v < w.weights.outerSize(); ++v)
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(w.weights, v); it; ++it) {
      std::snprintf(buf, sizeof buf, "%.10g", it.value());
      out += std::to_string(v) + "," + w.markers[std::size_t(it.col())] + "," + buf + "\n";
    }
  return out;
}

/// `w` as a JSON value (see the top of this header).
inline ordered_json weights_to_json(const InfluenceWeights& w) {
  ordered_json rows = ordered_json::array();
  for (Index v = 0; v < w.weights.outerSize(); ++v) {
    ordered_json row = ordered_json::array();
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(w.weights, v); it; ++it)
      row.push_back({it.col(), it.value()});
    rows.push_back(std::move(row));
  }
  return ordered_json{{"optimark_version", version_string},
                      {"kernel", w.kernel},
                      {"radius_mm", w.radius_mm},
                      {"max_influences", w.max_influences},
                      {"fallback_vertices", w.fallback},
                      {"markers", w.markers},
                      {"vertices", w.vertices()},
                      {"weights", rows}};
}

namespace detail {
inline InfluenceWeights finish_weights(std::vector<std::string> markers, Index vertices,
                                       const std::vector<Eigen::Triplet<double>>& t, const std::vector<Index>& line_of,
                                       const std::string& name, bool csv) {
  const auto where = [&](Index v) { return csv && v < Index(line_of.size()) ? "line " + std::to_string(line_of[std::size_t(v)]) : std::string(); };
  std::vector<double> sum(std::size_t(vertices), 0.0);
  std::vector<bool> seen(std::size_t(vertices), false);
  for (const auto& e : t) {
    sum[std::size_t(e.row())] += e.value();
    seen[std::size_t(e.row())] = true;
  }
  for (Index v = 0; v < vertices; ++v) {
    if (!seen[std::size_t(v)])
      throw parse_error("weights.missing_vertex", name, "", "vertex " + std::to_string(v) + " has no weight (vertices 0.." +
                                                                std::to_string(vertices - 1) + " expected)");
    if (std::abs(sum[std::size_t(v)] - 1) > 1e-6)
      throw parse_error("weights.sum", name, where(v), "the weights of vertex " + std::to_string(v) + " sum to " +
                                                          std::to_string(sum[std::size_t(v)]) + ", not 1");
  }
  InfluenceWeights w;
  w.markers = std::move(markers);
  w.weights.resize(vertices, Index(w.markers.size()));
  w.weights.setFromTriplets(t.begin(), t.end(), [](double, double) -> double {
    throw invalid_input("weights.duplicate", "a (vertex, marker) pair appears twice");
  });
  return w;
}
}  // namespace detail

/// Parses a weights CSV (see the top of this header).
inline InfluenceWeights parse_weights_csv(const std::string& text, const std::string& name = "<weights>") {
  std::vector<std::string> markers;
  std::map<std::string, Index> column;
  std::vector<Eigen::Triplet<double>> t;
  std::vector<Index> line_of;  // first line of each vertex
  std::map<std::pair<Index, Index>, Index> pairs;
  Index line = 0, vertices = 0;
  std::size_t pos = 0;
  std::string s;
  while (detail::next_line(text, pos, s)) {
    ++line;
    const std::string where = "line " + std::to_string(line);
    if (line == 1) {
      if (s != "vertex,marker,weight")
        throw parse_error("weights.header", name, where, "expected the header 'vertex,marker,weight', found '" + s + "'");
      continue;
    }
    if (s.empty()) continue;
    const std::size_t c1 = s.find(','), c2 = c1 == std::string::npos ? c1 : s.find(',', c1 + 1);
    if (c2 == std::string::npos || s.find(',', c2 + 1) != std::string::npos)
      throw parse_error("weights.row", name, where, "expected 3 fields vertex,marker,weight, found '" + s + "'");
    const std::string sv = s.substr(0, c1), sm = s.substr(c1 + 1, c2 - c1 - 1), sw = s.substr(c2 + 1);
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(sv.c_str(), &end, 10);
    if (sv.empty() || end != sv.c_str() + sv.size() || v < 0 || errno == ERANGE)
      throw parse_error("weights.vertex", name, where, "expected a vertex index >= 0, found '" + sv + "'");
    if (sm.empty()) throw parse_error("weights.marker", name, where, "empty marker name");
    const double w = std::strtod(sw.c_str(), &end);
    if (sw.empty() || end != sw.c_str() + sw.size() || !std::isfinite(w) || w < 0)
      throw parse_error("weights.weight", name, where, "expected a finite weight >= 0, found '" + sw + "'");
    auto it = column.find(sm);
    if (it == column.end()) {
      it = column.emplace(sm, Index(markers.size())).first;
      markers.push_back(sm);
    }
    if (!pairs.emplace(std::make_pair(Index(v), it->second), line).second)
      throw parse_error("weights.duplicate", name, where, "vertex " + sv + " and marker '" + sm + "' appear twice");
    if (Index(v) >= vertices) {
      vertices = Index(v) + 1;
      line_of.resize(std::size_t(vertices), line);
    }
    if (line_of[std::size_t(v)] == 0 || line_of[std::size_t(v)] > line) line_of[std::size_t(v)] = line;
    t.emplace_back(Index(v), it->second, w);
  }
  if (line == 0) throw parse_error("weights.header", name, "line 1", "empty file; expected the header 'vertex,marker,weight'");
  if (t.empty()) throw parse_error("weights.empty", name, "", "no weight rows");
  return detail::finish_weights(std::move(markers), vertices, t, line_of, name, true);
}

/// Parses a weights JSON (see the top of this header).
inline InfluenceWeights parse_weights_json(const std::string& text, const std::string& name = "<weights>") {
  const ordered_json j = parse_json_strict(text, name);
  const auto bad = [&](const std::string& what) { return parse_error("weights.shape", name, "", what); };
  if (!j.is_object() || !j.contains("markers") || !j["markers"].is_array() || !j.contains("weights") ||
      !j["weights"].is_array())
    throw bad("expected {\"markers\": [...], \"weights\": [[[k, w], ...], ...]}");
  std::vector<std::string> markers;
  for (const auto& m : j["markers"]) {
    if (!m.is_string()) throw bad("\"markers\" must hold names");
    markers.push_back(m.get<std::string>());
  }
  std::vector<Eigen::Triplet<double>> t;
  const Index vertices = Index(j["weights"].size());
  for (Index v = 0; v < vertices; ++v)
    for (const auto& e : j["weights"][std::size_t(v)]) {
      if (!e.is_array() || e.size() != 2 || !e[0].is_number_integer() || !e[1].is_number())
        throw bad("vertex " + std::to_string(v) + ": expected [marker index, weight] pairs");
      const Index k = e[0].get<Index>();
      const double w = e[1].get<double>();
      if (k < 0 || k >= Index(markers.size()))
        throw bad("vertex " + std::to_string(v) + ": marker index " + std::to_string(k) + " outside \"markers\"");
      if (!std::isfinite(w) || w < 0) throw bad("vertex " + std::to_string(v) + ": weight must be finite and >= 0");
      t.emplace_back(v, k, w);
    }
  InfluenceWeights w = detail::finish_weights(std::move(markers), vertices, t, {}, name, false);
  if (j.contains("kernel") && j["kernel"].is_string()) w.kernel = j["kernel"].get<std::string>();
  if (j.contains("radius_mm") && j["radius_mm"].is_number()) w.radius_mm = j["radius_mm"].get<double>();
  return w;
}

/// Parses weights by the extension of `name`: .json (any case), else CSV. Throws parse_error.
inline InfluenceWeights parse_weights(const std::string& text, const std::string& name) {
  return extension_of(name) == "json" ? parse_weights_json(text, name) : parse_weights_csv(text, name);
}

/// Reads weights by extension: .json (any case), else CSV. Throws io_error, parse_error.
inline InfluenceWeights read_weights(const std::string& path) { return parse_weights(read_file(path), path); }

/// The JSON text of `w`: one-space indentation, a final newline.
inline std::string format_weights_json(const InfluenceWeights& w) { return weights_to_json(w).dump(1) + "\n"; }

/// The bytes write_weights writes for `name`: .json (any case), else CSV.
inline std::string format_weights(const InfluenceWeights& w, const std::string& name) {
  return extension_of(name) == "json" ? format_weights_json(w) : format_weights_csv(w);
}

/// Writes weights by extension: .json (any case), else CSV. Throws io_error.
inline void write_weights(const std::string& path, const InfluenceWeights& w) {
  write_file(path, format_weights(w, path));
}

}  // namespace io
}  // namespace optimark
