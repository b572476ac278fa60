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
#pragma once

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../layout.hpp"
#include "../mirror.hpp"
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

}  // namespace io
}  // namespace optimark
