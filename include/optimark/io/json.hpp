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
//   Read back with parse_layout_json / read_layout_json (LayoutReport).
#pragma once

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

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
  return parse_regions_json(detail::read_file_bytes(path), path);
}

inline ordered_json regions_to_json(const RegionMap& map) {
  ordered_json regions = ordered_json::object();
  for (const Region& r : map.regions) regions[r.name] = r.markers;
  return ordered_json{{"regions", regions}};
}

inline void write_regions_json(const std::string& path, const RegionMap& map) {
  detail::write_file_atomically(path, regions_to_json(map).dump(2) + "\n");
}

/// The layout report (see the top of this header). `capture` is the one the layout was
/// computed from.
inline ordered_json layout_to_json(const LayoutResult& result, const Capture& capture) {
  ordered_json j;
  j["optimark_version"] = version_string;
  j["input"] = {{"source", capture.source},
                {"frames", capture.frames()},
                {"markers", capture.markers()},
                {"frame_rate", capture.frame_rate}};
  ordered_json params = {{"stride", result.parameters.stride},
                         {"refinement", result.refinement},
                         {"metric", result.metric}};
  if (result.parameters.target_count > 0) {
    params["target_count"] = result.parameters.target_count;
    j["target"] = {{"requested", result.target.requested},
                   {"achieved", result.target.achieved},
                   {"exact", result.target.exact},
                   {"refinement_candidates_tried", result.target.candidates}};
  }
  j["parameters"] = params;
  ordered_json regions = ordered_json::array();
  for (const RegionLayout& r : result.regions) {
    ordered_json clusters = ordered_json::array();
    for (const Cluster& c : r.clustering.clusters) {
      ordered_json members = ordered_json::array();
      for (Index m : c.members) members.push_back(r.markers[std::size_t(m)]);
      clusters.push_back({{"representative", r.markers[std::size_t(c.representative)]},
                          {"members", members}});
    }
    regions.push_back({{"name", r.name},
                       {"markers", r.markers},
                       {"frames_sampled", r.frames_sampled},
                       {"frames_used", r.frames_used},
                       {"frames_dropped", r.frames_sampled - r.frames_used},
                       {"rest_frame", r.rest_frame},
                       {"mean_correlation", r.mean_correlation},
                       {"threshold", r.threshold},
                       {"clusters", clusters}});
  }
  j["regions"] = regions;
  ordered_json layout = ordered_json::array();
  for (const LayoutMarker& m : result.layout)
    layout.push_back({{"name", m.name},
                      {"region", m.region},
                      {"position", {m.position.x(), m.position.y(), m.position.z()}}});
  j["layout"] = layout;
  j["excluded"] = result.excluded;
  return j;
}

/// The "mirror" section of the layout report: the plane and its twins.
inline ordered_json mirror_to_json(const SymmetryPlane& plane, const std::vector<MirroredMarker>& twins,
                                   double tolerance_mm) {
  ordered_json t = ordered_json::array();
  for (const auto& m : twins) t.push_back({{"name", m.name}, {"mirror_of", m.mirror_of}});
  return {{"plane", {{"normal", {plane.normal.x(), plane.normal.y(), plane.normal.z()}},
                     {"offset_mm", plane.offset},
                     {"method", plane.method},
                     {"markers_used", plane.markers_used},
                     {"rms_mm", plane.rms_mm}}},
          {"tolerance_mm", tolerance_mm},
          {"twins", t}};
}

inline void write_layout_json(const std::string& path, const LayoutResult& result, const Capture& capture) {
  detail::write_file_atomically(path, layout_to_json(result, capture).dump(2) + "\n");
}

/// A layout report read back (parse_layout_json): what influence, drive and evaluate need.
struct LayoutReport {
  struct Cluster {
    std::string representative;
    std::vector<std::string> members;
  };
  struct Region {
    std::string name;
    std::vector<std::string> markers;
    Index rest_frame = 0;  // "rest_frame" (0 when absent)
    std::vector<Cluster> clusters;
  };
  struct Marker {
    std::string name, region;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  // mm
    std::string mirror_of;                               // empty unless a mirrored twin
  };
  std::string source;            // "input"."source" ("" when absent)
  Index frames = -1, markers = -1;  // "input"."frames" / "markers" (-1 when absent)
  std::vector<Region> regions;
  std::vector<Marker> layout;
  bool has_plane = false;        // "mirror"."plane" present
  SymmetryPlane plane;
};

/// Parses a layout report (the shape at the top of this header). Throws parse_error
/// "layout_json.shape" naming the missing or mistyped field.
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
  if (!j.is_object() || !j.contains("regions") || !j["regions"].is_array() || !j.contains("layout") ||
      !j["layout"].is_array())
    throw bad("expected a layout report {\"regions\": [...], \"layout\": [...], ...} (optimark layout --json)");
  LayoutReport r;
  if (j.contains("input") && j["input"].is_object()) {
    const auto& in = j["input"];
    if (in.contains("source") && in["source"].is_string()) r.source = in["source"].get<std::string>();
    if (in.contains("frames") && in["frames"].is_number_integer()) r.frames = in["frames"].get<Index>();
    if (in.contains("markers") && in["markers"].is_number_integer()) r.markers = in["markers"].get<Index>();
  }
  for (std::size_t i = 0; i < j["regions"].size(); ++i) {
    const auto& g = j["regions"][i];
    const std::string where = "regions[" + std::to_string(i) + "]";
    LayoutReport::Region region;
    region.name = str(g, "name", where);
    region.markers = names(g, "markers", where);
    if (g.contains("rest_frame")) {
      if (!g["rest_frame"].is_number_integer() || g["rest_frame"].get<Index>() < 0)
        throw bad(where + ": \"rest_frame\" must be a frame index");
      region.rest_frame = g["rest_frame"].get<Index>();
    }
    if (!g.contains("clusters") || !g["clusters"].is_array()) throw bad(where + ": expected an array \"clusters\"");
    for (std::size_t k = 0; k < g["clusters"].size(); ++k) {
      const std::string cw = where + ".clusters[" + std::to_string(k) + "]";
      const auto& c = g["clusters"][k];
      region.clusters.push_back({str(c, "representative", cw), names(c, "members", cw)});
    }
    r.regions.push_back(std::move(region));
  }
  for (std::size_t i = 0; i < j["layout"].size(); ++i) {
    const auto& m = j["layout"][i];
    const std::string where = "layout[" + std::to_string(i) + "]";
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
  }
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
    r.plane.normal.normalize();
    r.plane.offset = p["offset_mm"].get<double>();
    if (p.contains("method") && p["method"].is_string()) r.plane.method = p["method"].get<std::string>();
    r.has_plane = true;
  }
  return r;
}

inline LayoutReport read_layout_json(const std::string& path) {
  return parse_layout_json(detail::read_file_bytes(path), path);
}

}  // namespace io
}  // namespace optimark
