// The viewer page: one self-contained HTML file that opens from disk, offline, with no server.
// It holds, in order: the panels (summary, regions, the chosen marker's details, legend,
// timeline), three.js and OrbitControls (assets.hpp), the page's data as JSON, its binary
// blocks (positions, errors, weights, the mesh) as base64, and viewer.js, which draws them.
//
// The pieces every page shares live here: the skeleton (Page), the capture's markers with their
// clusters and the moving positions (add_capture), and the mesh (add_mesh). layout_page.hpp,
// evaluate_page.hpp and influence_page.hpp fill a Page each.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../layout.hpp"
#include "../rig/mesh.hpp"
#include "../svg/drawing.hpp"
#include "../types.hpp"
#include "assets.hpp"
#include "frames.hpp"
#include "up_axis.hpp"

namespace optimark {
namespace html {

using json = nlohmann::ordered_json;

/// What every page may carry besides its data.
struct PageOptions {
  std::string title;   // default: the page kind's ("optimark layout", ...)
  std::string credit;  // the data's origin and licence, shown on the page (e.g. AnimFace's CC BY-SA 4.0)
  /// At most this many frames, and the positions' block at most this many bytes before base64:
  /// a longer capture keeps every k-th frame (frames.hpp). defaults = 800 frames, 24 MiB
  /// (35,709 markers x 117 frames).
  Index max_frames = 800;
  std::size_t max_position_bytes = std::size_t(24) << 20;
  /// The stage's up axis: "auto" (default: chosen from the data, up_axis.hpp) or +x, -x, ..., -z.
  std::string up = "auto";
};

/// A page being built: its data (JSON) and binary blocks, then text().
struct Page {
  std::string kind;  // "layout", "evaluate", "influence": which panels the skeleton has
  std::string title;
  json data = json::object();
  std::vector<std::pair<std::string, std::string>> blocks;  // element id, base64

  /// The whole file. Throws invalid_input "html.assets" when an asset would end its <script>.
  std::string text(const ViewerAssets& assets) const {
    for (const std::string* s : {&assets.three_js, &assets.orbit_controls_js, &assets.viewer_js})
      if (s->empty() || s->find("</script") != std::string::npos)
        throw invalid_input("html.assets", "a viewer script is empty or contains '</script': cannot inline it");
    std::string d = data.dump();
    // "</" inside a JSON string (a marker named "</script>") would end the element: "<\/" is
    // the same JSON string.
    for (std::size_t at = d.find("</"); at != std::string::npos; at = d.find("</", at + 3)) d.replace(at, 2, "<\\/");
    std::string s;
    s.reserve(d.size() + assets.three_js.size() + 4096 + [&] {
      std::size_t n = 0;
      for (const auto& b : blocks) n += b.second.size() + 96;
      return n;
    }());
    s += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + optimark::detail::xml_escape(title) +
         "</title>\n<style>\n" + style() + "</style>\n</head>\n<body>\n";
    s += "<div id=\"side\">\n<h1>" + optimark::detail::xml_escape(title) + "</h1>\n<div id=\"summary\"></div>\n";
    s += "<ul id=\"regions\"></ul>\n";
    if (kind == "evaluate")
      s += "<div class=\"controls\"><label>Method <select id=\"method\"></select></label>\n"
           "<label>Markers <select id=\"count\"></select></label></div>\n<div id=\"row-summary\"></div>\n";
    if (kind == "influence") s += "<div class=\"controls\"><label>Layout marker <select id=\"target\"></select></label></div>\n";
    s += "<div id=\"legend\" style=\"display:none\"><div id=\"legend-bar\"></div><span id=\"legend-lo\"></span>"
         "<span id=\"legend-hi\"></span></div>\n";
    s += "<div class=\"controls\"><label>Up <select id=\"up\"></select></label> <span id=\"up-reason\"></span></div>\n";
    s += "<div id=\"info\">Click a marker.</div>\n";
    if (kind == "evaluate") s += "<div id=\"chart\"></div>\n";
    s += "<div id=\"notes\"><div id=\"quantisation\"></div><div id=\"credit\"></div>\n"
         "<div>Drag to orbit, scroll to zoom, right-drag to pan. Drawn with three.js r111 (MIT licence), from "
         "Debian's libjs-three.</div></div>\n</div>\n";
    s += "<div id=\"stage\"><canvas id=\"view\"></canvas><div id=\"labels\"></div>\n"
         "<div id=\"timeline\"><button id=\"play\">Play</button><input type=\"range\" id=\"frame\" min=\"0\" max=\"0\" "
         "value=\"0\"><span id=\"frame-label\"></span></div>\n</div>\n";
    s += "<script>\n" + assets.three_js + "\n</script>\n<script>\n" + assets.orbit_controls_js + "\n</script>\n";
    s += "<script type=\"application/json\" id=\"optimark-data\">" + d + "</script>\n";
    for (const auto& [id, b64] : blocks)
      s += "<script type=\"application/octet-stream\" id=\"" + id + "\">" + b64 + "</script>\n";
    s += "<script>\n" + assets.viewer_js + "\n</script>\n</body>\n</html>\n";
    return s;
  }

 private:
  static std::string style() {
    return "html,body{margin:0;height:100%;font:13px 'DejaVu Sans',Arial,sans-serif;color:#222}\n"
           "body{display:flex}\n"
           "#side{width:380px;flex:none;overflow-y:auto;padding:12px 14px;box-sizing:border-box;background:#f5f5f3;"
           "border-right:1px solid #ccc}\n"
           "h1{font-size:17px;margin:0 0 8px}\n#summary div:first-child{font-weight:bold;font-size:14px}\n"
           "#regions{padding-left:18px;margin:6px 0}\n.controls label{display:inline-block;margin:6px 10px 6px 0}\n"
           "#row-summary{margin:4px 0 8px;font-weight:bold}\n"
           "#legend{margin:8px 0}\n#legend-bar{height:12px;border:1px solid #888}\n"
           "#legend-hi{float:right}\n#up-reason{color:#555;font-size:11px}\n#info{margin:10px 0;padding:8px;background:#fff;border:1px solid #ddd;"
           "min-height:40px}\n#info .name{font-weight:bold;font-size:14px;margin-bottom:4px}\n"
           "#chart svg{width:100%;height:auto}\n#notes{color:#555;font-size:11px;margin-top:10px}\n"
           "#notes div{margin-top:4px}\n"
           "#stage{position:relative;flex:1;overflow:hidden;background:#1e2228}\n"
           "#view{width:100%;height:100%;display:block}\n"
           "#labels{position:absolute;left:0;top:0;pointer-events:none}\n"
           ".label{position:absolute;color:#fff;font-size:11px;white-space:nowrap;text-shadow:0 0 3px #000}\n"
           "#timeline{position:absolute;left:12px;right:12px;bottom:10px;display:flex;gap:10px;align-items:center;"
           "color:#eee}\n#timeline input{flex:1}\n";
  }
};

/// Adds the capture to `page`: its markers (names, region, cluster as numbered by `result`'s
/// regions in order, each cluster's representative and colour, largest displacement), the
/// layout markers, and the moving positions (frames.hpp). `result` may be null (no clusters).
inline void add_capture(Page& page, const Capture& capture, const LayoutResult* result, const PageOptions& options) {
  const QuantisedFrames q = quantise_frames(capture, options.max_frames, options.max_position_bytes);
  const Index m = capture.markers();
  std::vector<Index> region(std::size_t(m), -1), cluster(std::size_t(m), -1), representative;
  std::vector<double> largest(std::size_t(m), -1.0);
  json palette = json::array(), regions = json::array(), layout = json::array();
  if (result) {
    for (std::size_t r = 0; r < result->regions.size(); ++r) {
      const RegionLayout& g = result->regions[r];
      for (std::size_t i = 0; i < g.marker_indices.size(); ++i) {
        region[std::size_t(g.marker_indices[i])] = Index(r);
        if (Index(i) < g.displacement.size()) largest[std::size_t(g.marker_indices[i])] = g.displacement(Index(i));
      }
      for (const Cluster& c : g.clustering.clusters) {
        const Index k = Index(representative.size());
        representative.push_back(g.marker_indices[std::size_t(c.representative)]);
        palette.push_back(optimark::detail::cluster_colour(std::size_t(k)));
        for (Index local : c.members) cluster[std::size_t(g.marker_indices[std::size_t(local)])] = k;
      }
      regions.push_back({{"name", g.name}, {"markers", g.markers.size()}, {"layout", g.clustering.clusters.size()}});
    }
    for (const LayoutMarker& l : result->layout) layout.push_back(l.marker);
  }
  if (palette.empty()) palette.push_back("#9aa0a6");
  json disp = json::array();
  for (double v : largest) disp.push_back(v >= 0 ? json(std::round(v * 1000) / 1000) : json(nullptr));
  page.data["credit"] = options.credit;
  page.data["regions"] = regions;
  page.data["markers"] = {{"names", capture.marker_names}, {"region", region}, {"cluster", cluster},
                          {"representative", representative}, {"palette", palette},
                          {"largest_displacement_mm", disp}};
  page.data["layout"] = {{"markers", layout}, {"twins", json::array()}};
  page.data["view"] = view_json(choose_view(capture, options.up));
  page.data["frames"] = {{"count", q.frames},
                         {"markers", q.markers},
                         {"lo", {q.lo(0), q.lo(1), q.lo(2)}},
                         {"step", {q.step(0), q.step(1), q.step(2)}},
                         {"stride", q.frame_stride},
                         {"rate", capture.frame_rate / double(q.frame_stride)},
                         {"capture_rate", capture.frame_rate},
                         {"capture_frames", capture.frames()},
                         {"max_error_mm", q.max_error_mm()}};
  page.blocks.emplace_back("optimark-positions", little_endian_base64(q.codes));
}

/// Adds `mesh` (positions in mm, in the capture's frame; polygons as triangle fans).
inline void add_mesh(Page& page, const Mesh& mesh) {
  validate_mesh(mesh);
  std::vector<float> v(std::size_t(mesh.vertex_count()) * 3);
  for (Index i = 0; i < mesh.vertex_count(); ++i)
    for (int a = 0; a < 3; ++a) v[std::size_t(3 * i + a)] = float(mesh.vertices(i, a));
  std::vector<std::uint32_t> f;
  for (const MeshFace& face : mesh.faces)
    for (std::size_t k = 1; k + 1 < face.vertex.size(); ++k)
      for (Index x : {face.vertex[0], face.vertex[k], face.vertex[k + 1]}) f.push_back(std::uint32_t(x));
  page.data["mesh"] = {{"vertices", mesh.vertex_count()}, {"faces", f.size() / 3}};
  page.blocks.emplace_back("optimark-mesh-vertices", little_endian_base64(v));
  page.blocks.emplace_back("optimark-mesh-faces", little_endian_base64(f));
}

}  // namespace html
}  // namespace optimark
