// Resolving a region map against a capture: names to marker indices, with the checks of
// docs/method.md "Input" (every marker in at most one region; unlisted markers excluded).
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "errors.hpp"
#include "types.hpp"

namespace optimark {

/// A region with its markers as capture column indices (marker m = columns 3m..3m+2).
struct ResolvedRegion {
  std::string name;
  std::vector<Index> markers;  // capture marker indices, in the region's declared order
};

/// The result of matching a RegionMap to a Capture.
struct ResolvedRegions {
  std::vector<ResolvedRegion> regions;  // in the map's order
  std::vector<std::string> excluded;    // capture markers listed in no region, capture order
};

/// Matches `map` to `capture`. Throws invalid_input when a region is empty or named twice,
/// when a listed marker is absent from the capture ("regions.unknown_marker"), or when a
/// marker is listed twice, in one region or in two ("regions.duplicate_marker").
inline ResolvedRegions resolve_regions(const Capture& capture, const RegionMap& map) {
  std::unordered_map<std::string, Index> by_name;
  for (Index i = 0; i < capture.markers(); ++i)
    by_name.emplace(capture.marker_names[std::size_t(i)], i);
  if (map.regions.empty())
    throw invalid_input("regions.empty_map", "the region map names no region");

  ResolvedRegions out;
  std::unordered_map<std::string, std::string> owner;  // marker -> region
  std::unordered_map<std::string, bool> region_seen;
  std::vector<bool> used(std::size_t(capture.markers()), false);
  for (const Region& region : map.regions) {
    if (region.name.empty())
      throw invalid_input("regions.empty_name", "a region has an empty name");
    if (!region_seen.emplace(region.name, true).second)
      throw invalid_input("regions.duplicate_region",
                          "region '" + region.name + "' is named twice in the region map");
    if (region.markers.empty())
      throw invalid_input("regions.empty_region",
                          "region '" + region.name + "' lists no marker");
    ResolvedRegion resolved{region.name, {}};
    for (const std::string& marker : region.markers) {
      auto found = by_name.find(marker);
      if (found == by_name.end())
        throw invalid_input("regions.unknown_marker",
                            "region '" + region.name + "' lists marker '" + marker +
                                "', which capture '" + capture.source + "' does not have");
      auto ins = owner.emplace(marker, region.name);
      if (!ins.second)
        throw invalid_input("regions.duplicate_marker",
                            "marker '" + marker + "' is listed in region '" + ins.first->second +
                                "' and again in region '" + region.name + "'");
      resolved.markers.push_back(found->second);
      used[std::size_t(found->second)] = true;
    }
    out.regions.push_back(std::move(resolved));
  }
  for (Index i = 0; i < capture.markers(); ++i)
    if (!used[std::size_t(i)]) out.excluded.push_back(capture.marker_names[std::size_t(i)]);
  return out;
}

/// Regions inferred from marker names, for files whose names encode them (`--regions-by-prefix`).
/// Rule: a marker's region is its name up to the first separator (_ . - space) or digit,
/// lower-cased; a leading side letter L or R is dropped when swapping it gives another marker
/// of the capture (Leye_Up and Reye_Up are both "eye"; Lips_Up stays "lips"). A name with no
/// such prefix goes to region "other". Regions in order of first appearance, markers in
/// capture order.
inline RegionMap regions_by_prefix(const Capture& capture) {
  RegionMap map;
  std::unordered_map<std::string, std::size_t> where;
  for (const std::string& name : capture.marker_names) {
    std::string stem = name;
    if (stem.size() > 1 && (stem[0] == 'L' || stem[0] == 'R')) {
      std::string twin = stem;
      twin[0] = stem[0] == 'L' ? 'R' : 'L';
      if (capture.find(twin) >= 0) stem.erase(0, 1);
    }
    std::string prefix;
    for (char c : stem) {
      if (c == '_' || c == '.' || c == '-' || c == ' ' || (c >= '0' && c <= '9')) break;
      prefix += char((c >= 'A' && c <= 'Z') ? c - 'A' + 'a' : c);
    }
    if (prefix.empty()) prefix = "other";
    auto it = where.find(prefix);
    if (it == where.end()) {
      it = where.emplace(prefix, map.regions.size()).first;
      map.regions.push_back(Region{prefix, {}});
    }
    map.regions[it->second].markers.push_back(name);
  }
  return map;
}

}  // namespace optimark
