// The layout page: every dense marker coloured by its cluster, the layout markers large and
// labelled, mirrored twins as rings, the regions listed with their counts; click a marker for
// its name, region, cluster (highlighted) and largest displacement; play the capture; with a
// mesh, the mesh under the markers. The summary is the SVG legend's (svg/layout_svg.hpp).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "../layout.hpp"
#include "../rig/mesh.hpp"
#include "../rig/mirror.hpp"
#include "../types.hpp"
#include "page.hpp"

namespace optimark {
namespace html {

struct LayoutPageOptions : PageOptions {
  std::vector<MirroredMarker> twins;  // drawn as rings at their rest positions
  /// Replaces the summary's second line ("refinement factor ..., metric, stride N"), e.g.
  /// "method optimized, stride 5" for a layout of another method. default = empty.
  std::string method_line;
  const Mesh* mesh = nullptr;  // drawn under the markers when set
};

/// The page of `result`, a layout of `capture` (see the top).
inline Page layout_page(const Capture& capture, const LayoutResult& result, const LayoutPageOptions& options = {}) {
  Page page;
  page.kind = "layout";
  page.title = options.title.empty() ? "optimark layout" : options.title;
  page.data["kind"] = "layout";
  add_capture(page, capture, &result, options);
  Index dense = 0;
  for (const auto& r : result.regions) dense += Index(r.markers.size());
  json summary = json::array();
  char buf[200];
  std::snprintf(buf, sizeof buf, "%zu layout markers from %lld", result.layout.size(), static_cast<long long>(dense));
  summary.push_back(buf);
  if (!options.twins.empty()) summary.push_back("+ " + std::to_string(options.twins.size()) + " mirrored twins (rings)");
  if (!options.method_line.empty()) summary.push_back(options.method_line);
  else {
    std::snprintf(buf, sizeof buf, "refinement factor %.4g, %s, stride %lld", result.refinement, result.metric.c_str(),
                  static_cast<long long>(result.parameters.stride));
    summary.push_back(buf);
  }
  if (!result.excluded.empty()) summary.push_back(std::to_string(result.excluded.size()) + " excluded (in no region), grey");
  summary.push_back("Regions (markers \u2192 layout markers):");
  page.data["summary"] = summary;
  json twins = json::array();
  for (const MirroredMarker& t : options.twins)
    twins.push_back({{"name", t.name}, {"mirror_of", t.mirror_of}, {"position", {t.position(0), t.position(1), t.position(2)}}});
  page.data["layout"]["twins"] = twins;
  if (options.mesh) add_mesh(page, *options.mesh);
  return page;
}

}  // namespace html
}  // namespace optimark
