// JSON in and out: the regions file and the layout report. Needs nlohmann/json
// (Debian: nlohmann-json3-dev); not included by optimark.hpp.
//
// Regions file:  {"regions": {"<region>": ["<marker>", ...], ...}}
//   Regions keep the file's order. A name repeated as a key anywhere is an error.
// Layout report: {"parameters": {"stride", "refinement", "metric", ...},
//                 "regions": [{"name", "markers", "frames_used", "mean_correlation",
//                              "threshold", "clusters": [{"representative", "members"}]}],
//                 "layout": [{"name", "region", "position": [x, y, z]}], "excluded": [...]}
//   This shape is a contract: fields may be added, never renamed or removed. Regions in the
//   regions file's order, clusters in creation order, members after reallocation including
//   the representative, in the region's marker order. Positions in mm at the rest frame.
//   With --mirror, "layout" also holds the twins (with "mirror_of") and "mirror" the plane.
//   With gap filling, each region also holds "samples_filled". Further top-level sections
//   (the CLI's pre-processing report) come after "excluded", "mirror" last.
//   In memory: LayoutReport, built by layout_report(result, capture, options), written by
//   layout_to_json / format_layout_json / write_layout_json, read back by parse_layout_json /
//   read_layout_json; read then written, a report gives the same bytes.
// Verbs (io.hpp): X_to_json gives a JSON value, format_X_json its text, write_X_json the file;
// parse_X_json reads text, read_X_json a file. No warnings: any irregularity is an error.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "../clean/stabilize.hpp"
#include "../errors.hpp"
#include "../layout.hpp"
#include "../rig/mirror.hpp"
#include "../types.hpp"
#include "../version.hpp"
#include "detail/file_io.hpp"

namespace optimark {
namespace io {

using ordered_json = nlohmann::ordered_json;

/// Parses JSON text, refusing duplicate keys (nlohmann keeps the last one silently).
inline ordered_json parse_json_strict(const std::string& text, const std::string& name) {
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  auto callback = [&](int, ordered_json::parse_event_t event, ordered_json& parsed) {
    using E = ordered_json::parse_event_t;
    if (event == E::object_start) keys.emplace_back();
    if (event == E::object_end && !keys.empty()) keys.pop_back();
    if (event == E::key && !keys.empty() && !keys.back().insert(parsed.get<std::string>()).second &&
        duplicate.empty())
      duplicate = parsed.get<std::string>();
    return true;
  };
  try {
    ordered_json j = ordered_json::parse(text, callback);
    if (!duplicate.empty())
      throw parse_error("json.duplicate_key", name, "", "key '" + duplicate + "' appears twice in one object");
    return j;
  } catch (const ordered_json::parse_error& e) {
    throw parse_error("json.syntax", name, "byte " + std::to_string(e.byte), e.what());
  } catch (const ordered_json::out_of_range& e) {  // a number beyond double's range: 1e400
    throw parse_error("json.number", name, "", e.what());
  }
}

/// Parses a regions file (see the top of this header).
inline RegionMap parse_regions_json(const std::string& text, const std::string& name = "<regions>") {
  const ordered_json j = parse_json_strict(text, name);
  if (!j.is_object() || !j.contains("regions") || !j["regions"].is_object())
    throw parse_error("regions.shape", name, "",
                      "expected {\"regions\": {\"<region>\": [\"<marker>\", ...], ...}}");
  RegionMap map;
  for (const auto& item : j["regions"].items()) {
    if (!item.value().is_array())
      throw parse_error("regions.shape", name, "",
                        "region '" + item.key() + "': expected an array of marker names");
    Region region{item.key(), {}};
    for (const auto& m : item.value()) {
      if (!m.is_string())
        throw parse_error("regions.shape", name, "",
                          "region '" + item.key() + "': expected marker names (strings), found " + m.dump());
      region.markers.push_back(m.get<std::string>());
    }
    map.regions.push_back(std::move(region));
  }
  if (map.regions.empty()) throw parse_error("regions.shape", name, "", "the file names no region");
  return map;
}

inline RegionMap read_regions_json(const std::string& path) {
  return parse_regions_json(read_file(path), path);
}

/// The regions file as a JSON value (to embed in a larger document).
inline ordered_json regions_to_json(const RegionMap& map) {
  ordered_json regions = ordered_json::object();
  for (const Region& r : map.regions) regions[r.name] = r.markers;
  return ordered_json{{"regions", regions}};
}

/// The regions file as written: two-space indentation, a final newline.
inline std::string format_regions_json(const RegionMap& map) { return regions_to_json(map).dump(2) + "\n"; }

inline void write_regions_json(const std::string& path, const RegionMap& map) {
  write_file(path, format_regions_json(map));
}

/// A layout report in memory: everything format_layout_json writes and parse_layout_json
/// reads. Built from a layout with layout_report(); a report read back and written again gives
/// the same bytes (for reports optimark wrote).
struct LayoutReport {
  struct Cluster {
    std::string representative;
    std::vector<std::string> members;  // in the region's marker order, representative included
  };
  struct Region {
    std::string name;
    std::vector<std::string> markers;
    Index rest_frame = 0;        // "rest_frame" (0 when absent)
    Index frames_sampled = 0;    // every stride-th frame (0 when absent)
    Index frames_used = 0;       // after listwise deletion (0 when absent)
    double mean_correlation = 0; // mu (0 when absent)
    double threshold = 0;        // tau = f * mu (0 when absent)
    std::vector<Cluster> clusters;
    Index samples_filled = -1;   // samples the gap filling supplied; -1 = no gap filling (absent)
  };
  struct Marker {
    std::string name, region;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  // mm
    std::string mirror_of;                               // empty unless a mirrored twin
  };
  std::string version = version_string;  // "optimark_version"
  std::string source;                    // "input"."source" ("" when absent)
  Index frames = -1, markers = -1;       // "input"."frames" / "markers" (-1 when absent)
  double frame_rate = 0;                 // "input"."frame_rate", Hz (0 when absent)
  Index stride = 0;                      // "parameters"."stride" (0 when absent)
  double refinement = 0;                 // the factor used (0 when absent)
  std::string metric, gaps;              // "parameters"."metric" / "gaps" ("" when absent)
  Index target_count = 0;                // > 0: target-count mode, "target" written
  TargetSearch target;
  /// Further "parameters" keys, in order, written after "gaps" (an object).
  ordered_json extra_parameters = ordered_json::object();
  std::vector<Region> regions;
  std::vector<Marker> layout;            // representatives, then the mirrored twins
  std::vector<std::string> excluded;     // capture markers in no region
  /// Further top-level sections, in order, written after "excluded" (the CLI's
  /// pre-processing report: "gap_filling", "stabilization"); an object.
  ordered_json sections = ordered_json::object();
  bool has_plane = false;                // "mirror" present
  SymmetryPlane plane;                   // its plane, normal normalised on read
  SymmetryPlane plane_as_written;        // the plane as in the file (what is written back)
  double mirror_tolerance_mm = 0;        // "mirror"."tolerance_mm"
};

/// What a layout report holds beyond the layout itself (all optional).
struct LayoutReportOptions {
  /// The mirror step: its plane, tolerance (mm) and twins (mirror_layout). Written as the
  /// "mirror" section and the twins appended to "layout" with "mirror_of".
  struct Mirror {
    SymmetryPlane plane;
    std::vector<MirroredMarker> twins;
    double tolerance_mm = 0;
  };
  std::optional<Mirror> mirror;
  /// Samples the gap filling supplied, by capture marker index (size = capture.markers()):
  /// each region then reports their sum as "samples_filled". Absent = no gap filling.
  std::optional<std::vector<Index>> samples_filled_per_marker;
  /// Further top-level sections (an object), written after "excluded", e.g. the CLI's
  /// pre-processing report. Their names must not be the report's own.
  ordered_json sections = ordered_json::object();
};

namespace detail {
inline bool is_layout_report_key(const std::string& key) {
  for (const char* k : {"optimark_version", "input", "target", "parameters", "regions", "layout", "excluded", "mirror"})
    if (key == k) return true;
  return false;
}
}  // namespace detail

/// The head stabilisation's report (clean/stabilize.hpp) as the "stabilization" section the
/// layout and evaluation reports carry: {"markers", "automatic", "rest_frame",
/// "rms_residual_mm", "max_residual_mm", "frames_unaligned"}.
inline ordered_json stabilization_to_json(const StabilizeReport& r) {
  return {{"markers", r.markers},
          {"automatic", r.automatic},
          {"rest_frame", r.rest_frame},
          {"rms_residual_mm", r.rms_residual_mm},
          {"max_residual_mm", r.max_residual_mm},
          {"frames_unaligned", r.frames_unaligned}};
}

/// The report of a layout computed from `capture` (see the top of this header).
inline LayoutReport layout_report(const LayoutResult& result, const Capture& capture,
                                  const LayoutReportOptions& options = {}) {
  if (!options.sections.is_object())
    throw invalid_input("layout_json.section", "the extra sections of a layout report must be a JSON object");
  for (const auto& item : options.sections.items())
    if (detail::is_layout_report_key(item.key()))
      throw invalid_input("layout_json.section", "extra section '" + item.key() + "' would replace the report's own");
  const auto& filled = options.samples_filled_per_marker;
  if (filled && Index(filled->size()) != capture.markers())
    throw invalid_input("layout_json.samples_filled",
                        "samples_filled_per_marker has " + std::to_string(filled->size()) + " entries for " +
                            std::to_string(capture.markers()) + " markers");
  LayoutReport r;
  r.source = capture.source;
  r.frames = capture.frames();
  r.markers = capture.markers();
  r.frame_rate = capture.frame_rate;
  r.stride = result.parameters.stride;
  r.refinement = result.refinement;
  r.metric = result.metric;
  r.gaps = result.parameters.pairwise_complete ? "pairwise-complete" : "listwise";
  // The covariance kernel that ran (e.g. "simd-avx512"): the numbers do not depend on it
  // beyond rounding, but a reader comparing reports across machines wants to know.
  if (!result.kernel.empty()) r.extra_parameters["kernel"] = result.kernel;
  r.target_count = result.parameters.target_count;
  r.target = result.target;
  for (const RegionLayout& g : result.regions) {
    LayoutReport::Region region;
    region.name = g.name;
    region.markers = g.markers;
    region.rest_frame = g.rest_frame;
    region.frames_sampled = g.frames_sampled;
    region.frames_used = g.frames_used;
    region.mean_correlation = g.mean_correlation;
    region.threshold = g.threshold;
    for (const Cluster& c : g.clustering.clusters) {
      LayoutReport::Cluster cluster{g.markers[std::size_t(c.representative)], {}};
      for (Index m : c.members) cluster.members.push_back(g.markers[std::size_t(m)]);
      region.clusters.push_back(std::move(cluster));
    }
    if (filled) {
      region.samples_filled = 0;
      for (Index m : g.marker_indices) region.samples_filled += (*filled)[std::size_t(m)];
    }
    r.regions.push_back(std::move(region));
  }
  for (const LayoutMarker& m : result.layout) r.layout.push_back({m.name, m.region, m.position, ""});
  r.excluded = result.excluded;
  r.sections = options.sections;
  if (options.mirror) {
    for (const MirroredMarker& t : options.mirror->twins) r.layout.push_back({t.name, t.region, t.position, t.mirror_of});
    r.has_plane = true;
    r.plane = r.plane_as_written = options.mirror->plane;
    r.mirror_tolerance_mm = options.mirror->tolerance_mm;
  }
  return r;
}

/// The report as JSON, in the contract's key order.
inline ordered_json layout_to_json(const LayoutReport& r) {
  ordered_json j;
  j["optimark_version"] = r.version;
  j["input"] = {{"source", r.source}, {"frames", r.frames}, {"markers", r.markers}, {"frame_rate", r.frame_rate}};
  ordered_json params = {{"stride", r.stride}, {"refinement", r.refinement}, {"metric", r.metric}};
  if (r.target_count > 0) {
    params["target_count"] = r.target_count;
    j["target"] = {{"requested", r.target.requested},
                   {"achieved", r.target.achieved},
                   {"exact", r.target.exact},
                   {"refinement_candidates_tried", r.target.candidates}};
    if (!r.target.exhaustive) {
      j["target"]["search"] = "bisection (a region above the matrix-free threshold)";
      // What the bisection's clusterings cost: rows of R computed, and the rows kept between them.
      j["target"]["row_cache"] = {{"rows_computed", r.target.rows_computed},
                                  {"limit_bytes", r.target.row_cache_limit_bytes},
                                  {"peak_bytes", r.target.row_cache_peak_bytes}};
    }
  }
  params["gaps"] = r.gaps;
  for (const auto& item : r.extra_parameters.items()) params[item.key()] = item.value();
  j["parameters"] = params;
  ordered_json regions = ordered_json::array();
  for (const LayoutReport::Region& g : r.regions) {
    ordered_json clusters = ordered_json::array();
    for (const LayoutReport::Cluster& c : g.clusters)
      clusters.push_back({{"representative", c.representative}, {"members", c.members}});
    ordered_json region = {{"name", g.name},
                           {"markers", g.markers},
                           {"frames_sampled", g.frames_sampled},
                           {"frames_used", g.frames_used},
                           {"frames_dropped", g.frames_sampled - g.frames_used},
                           {"rest_frame", g.rest_frame},
                           {"mean_correlation", g.mean_correlation},
                           {"threshold", g.threshold},
                           {"clusters", clusters}};
    if (g.samples_filled >= 0) region["samples_filled"] = g.samples_filled;
    regions.push_back(std::move(region));
  }
  j["regions"] = regions;
  ordered_json layout = ordered_json::array();
  ordered_json twins = ordered_json::array();
  for (const LayoutReport::Marker& m : r.layout) {
    ordered_json marker = {{"name", m.name},
                           {"region", m.region},
                           {"position", {m.position.x(), m.position.y(), m.position.z()}}};
    if (!m.mirror_of.empty()) {
      marker["mirror_of"] = m.mirror_of;
      twins.push_back({{"name", m.name}, {"mirror_of", m.mirror_of}});
    }
    layout.push_back(std::move(marker));
  }
  j["layout"] = layout;
  j["excluded"] = r.excluded;
  for (const auto& item : r.sections.items()) j[item.key()] = item.value();
  if (r.has_plane) {
    const SymmetryPlane& p = r.plane_as_written;
    j["mirror"] = {{"plane", {{"normal", {p.normal.x(), p.normal.y(), p.normal.z()}},
                              {"offset_mm", p.offset},
                              {"method", p.method},
                              {"markers_used", p.markers_used},
                              {"rms_mm", p.rms_mm}}},
                   {"tolerance_mm", r.mirror_tolerance_mm},
                   {"twins", twins}};
  }
  return j;
}

inline ordered_json layout_to_json(const LayoutResult& result, const Capture& capture,
                                   const LayoutReportOptions& options = {}) {
  return layout_to_json(layout_report(result, capture, options));
}

/// The report as written to a file: two-space indentation, a final newline.
inline std::string format_layout_json(const LayoutReport& report) { return layout_to_json(report).dump(2) + "\n"; }

inline void write_layout_json(const std::string& path, const LayoutReport& report) {
  write_file(path, format_layout_json(report));
}

inline void write_layout_json(const std::string& path, const LayoutResult& result, const Capture& capture,
                              const LayoutReportOptions& options = {}) {
  write_layout_json(path, layout_report(result, capture, options));
}

/// Parses a layout report (the shape at the top of this header). Throws parse_error
/// "layout_json.shape" naming the missing or mistyped field. Only "regions" (name, markers,
/// clusters) and "layout" (name, region, position) are required; the other fields take the
/// defaults in LayoutReport when absent, and are refused when mistyped.
inline LayoutReport parse_layout_json(const std::string& text, const std::string& name = "<layout>") {
  const ordered_json j = parse_json_strict(text, name);
  const auto bad = [&](const std::string& what) { return parse_error("layout_json.shape", name, "", what); };
  const auto str = [&](const ordered_json& o, const char* key, const std::string& where) {
    if (!o.is_object() || !o.contains(key) || !o[key].is_string())
      throw bad(where + ": expected a string \"" + key + "\"");
    return o[key].get<std::string>();
  };
  const auto names = [&](const ordered_json& o, const char* key, const std::string& where) {
    if (!o.contains(key) || !o[key].is_array()) throw bad(where + ": expected an array \"" + key + "\"");
    std::vector<std::string> out;
    for (const auto& e : o[key]) {
      if (!e.is_string()) throw bad(where + ": \"" + key + "\" must hold marker names");
      out.push_back(e.get<std::string>());
    }
    return out;
  };
  // Optional fields: read into `out` when present, refused when mistyped.
  const auto opt_str = [&](const ordered_json& o, const char* key, const std::string& where, std::string& out) {
    if (o.contains(key)) out = str(o, key, where);
  };
  const auto opt_int = [&](const ordered_json& o, const char* key, const std::string& where, Index& out) {
    if (!o.contains(key)) return;
    if (!o[key].is_number_integer()) throw bad(where + ": \"" + key + "\" must be an integer");
    out = o[key].get<Index>();
  };
  const auto opt_num = [&](const ordered_json& o, const char* key, const std::string& where, double& out) {
    if (!o.contains(key)) return;
    if (!o[key].is_number()) throw bad(where + ": \"" + key + "\" must be a number");
    out = o[key].get<double>();
  };
  const auto opt_object = [&](const ordered_json& o, const char* key) -> const ordered_json* {
    if (!o.contains(key)) return nullptr;
    if (!o[key].is_object()) throw bad(std::string("\"") + key + "\" must be an object");
    return &o[key];
  };
  if (!j.is_object() || !j.contains("regions") || !j["regions"].is_array() || !j.contains("layout") ||
      !j["layout"].is_array())
    throw bad("expected a layout report {\"regions\": [...], \"layout\": [...], ...} (optimark layout --json)");
  LayoutReport r;
  r.version = "";
  opt_str(j, "optimark_version", "report", r.version);
  if (const ordered_json* in = opt_object(j, "input")) {
    opt_str(*in, "source", "input", r.source);
    opt_int(*in, "frames", "input", r.frames);
    opt_int(*in, "markers", "input", r.markers);
    opt_num(*in, "frame_rate", "input", r.frame_rate);
  }
  if (const ordered_json* p = opt_object(j, "parameters")) {
    for (const auto& item : p->items()) {
      const std::string& key = item.key();
      if (key == "stride") opt_int(*p, "stride", "parameters", r.stride);
      else if (key == "refinement") opt_num(*p, "refinement", "parameters", r.refinement);
      else if (key == "metric") opt_str(*p, "metric", "parameters", r.metric);
      else if (key == "gaps") opt_str(*p, "gaps", "parameters", r.gaps);
      else if (key == "target_count") opt_int(*p, "target_count", "parameters", r.target_count);
      else r.extra_parameters[key] = item.value();
    }
  }
  if (const ordered_json* t = opt_object(j, "target")) {
    opt_int(*t, "requested", "target", r.target.requested);
    opt_int(*t, "achieved", "target", r.target.achieved);
    opt_int(*t, "refinement_candidates_tried", "target", r.target.candidates);
    if (t->contains("exact")) {
      if (!(*t)["exact"].is_boolean()) throw bad("target: \"exact\" must be true or false");
      r.target.exact = (*t)["exact"].get<bool>();
    }
    r.target.exhaustive = !t->contains("search");
    if (const ordered_json* c = opt_object(*t, "row_cache")) {
      Index limit = 0, peak = 0;
      opt_int(*c, "rows_computed", "target.row_cache", r.target.rows_computed);
      opt_int(*c, "limit_bytes", "target.row_cache", limit);
      opt_int(*c, "peak_bytes", "target.row_cache", peak);
      if (limit < 0 || peak < 0) throw bad("target.row_cache: byte counts must not be negative");
      r.target.row_cache_limit_bytes = std::size_t(limit);
      r.target.row_cache_peak_bytes = std::size_t(peak);
    }
  }
  // Each element of the array j[key], with its place in messages ("regions[2]").
  const auto each = [&](const char* key, const auto& read) {
    for (std::size_t i = 0; i < j[key].size(); ++i) read(j[key][i], std::string(key) + "[" + std::to_string(i) + "]");
  };
  each("regions", [&](const ordered_json& g, const std::string& where) {
    LayoutReport::Region region;
    region.name = str(g, "name", where);
    region.markers = names(g, "markers", where);
    if (g.contains("rest_frame")) {
      if (!g["rest_frame"].is_number_integer() || g["rest_frame"].get<Index>() < 0)
        throw bad(where + ": \"rest_frame\" must be a frame index");
      region.rest_frame = g["rest_frame"].get<Index>();
    }
    opt_int(g, "frames_sampled", where, region.frames_sampled);
    opt_int(g, "frames_used", where, region.frames_used);
    opt_num(g, "mean_correlation", where, region.mean_correlation);
    opt_num(g, "threshold", where, region.threshold);
    opt_int(g, "samples_filled", where, region.samples_filled);
    if (!g.contains("clusters") || !g["clusters"].is_array()) throw bad(where + ": expected an array \"clusters\"");
    for (std::size_t k = 0; k < g["clusters"].size(); ++k) {
      const std::string cw = where + ".clusters[" + std::to_string(k) + "]";
      const auto& c = g["clusters"][k];
      region.clusters.push_back({str(c, "representative", cw), names(c, "members", cw)});
    }
    r.regions.push_back(std::move(region));
  });
  each("layout", [&](const ordered_json& m, const std::string& where) {
    LayoutReport::Marker marker;
    marker.name = str(m, "name", where);
    marker.region = str(m, "region", where);
    if (!m.contains("position") || !m["position"].is_array() || m["position"].size() != 3)
      throw bad(where + ": expected \"position\": [x, y, z]");
    for (int a = 0; a < 3; ++a) {
      if (!m["position"][std::size_t(a)].is_number()) throw bad(where + ": \"position\" must hold 3 numbers");
      marker.position(a) = m["position"][std::size_t(a)].get<double>();
    }
    if (m.contains("mirror_of")) marker.mirror_of = str(m, "mirror_of", where);
    r.layout.push_back(std::move(marker));
  });
  if (j.contains("excluded")) r.excluded = names(j, "excluded", "report");
  for (const auto& item : j.items())
    if (!detail::is_layout_report_key(item.key())) r.sections[item.key()] = item.value();
  if (j.contains("mirror") && j["mirror"].is_object() && j["mirror"].contains("plane")) {
    const auto& p = j["mirror"]["plane"];
    if (!p.is_object() || !p.contains("normal") || !p["normal"].is_array() || p["normal"].size() != 3 ||
        !p.contains("offset_mm") || !p["offset_mm"].is_number())
      throw bad("mirror.plane: expected {\"normal\": [x, y, z], \"offset_mm\": d}");
    for (int a = 0; a < 3; ++a) {
      if (!p["normal"][std::size_t(a)].is_number()) throw bad("mirror.plane.normal must hold 3 numbers");
      r.plane.normal(a) = p["normal"][std::size_t(a)].get<double>();
    }
    if (!(r.plane.normal.norm() > 0)) throw bad("mirror.plane.normal is zero");
    r.plane.offset = p["offset_mm"].get<double>();
    opt_str(p, "method", "mirror.plane", r.plane.method);
    opt_int(p, "markers_used", "mirror.plane", r.plane.markers_used);
    opt_num(p, "rms_mm", "mirror.plane", r.plane.rms_mm);
    opt_num(j["mirror"], "tolerance_mm", "mirror", r.mirror_tolerance_mm);
    r.plane_as_written = r.plane;
    r.plane.normal.normalize();
    r.has_plane = true;
  }
  return r;
}

inline LayoutReport read_layout_json(const std::string& path) {
  return parse_layout_json(read_file(path), path);
}

}  // namespace io
}  // namespace optimark
