// The layout picture (the paper's figures 6 and 10): a front view and a side view of the
// face, every dense marker a dot coloured by its cluster, a thin line to its representative,
// representatives drawn larger and outlined, each region's outline (convex hull) and name,
// mirrored twins as dashed rings, stabilisation markers as black squares, and a legend with
// the counts and the refinement factor. Plain SVG 1.1, no scripts, deterministic bytes.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../layout.hpp"
#include "../rig/mirror.hpp"
#include "../types.hpp"
#include "drawing.hpp"

namespace optimark {

/// How to draw the layout picture.
struct SvgOptions {
  /// Capture axis drawn left to right (0 = x, 1 = y, 2 = z). default = 0 (x): with x towards
  /// the actor's left, the actor's right half is on the viewer's left, as a camera sees it.
  int horizontal_axis = 0;
  /// Capture axis drawn bottom to top. default = 1 (y up).
  int vertical_axis = 1;
  /// Flip either axis (e.g. a capture whose x points to the actor's right). default = false.
  bool flip_horizontal = false;
  bool flip_vertical = false;
  /// Drawing area for the face, in px (the legend is added to the right). default = 640.
  double face_size_px = 640;
  /// A title line; empty = "optimark layout". A credit line (data source, licence) under it.
  std::string title;
  std::string credit;
  /// Also draw a side view (depth, the third axis, left to right; same vertical axis).
  /// default = true.
  bool side_view = true;
  /// Mirrored twins to draw (dashed rings at their positions). default = none.
  std::vector<MirroredMarker> twins;
  /// Stabilisation markers to mark (black squares). default = none.
  std::vector<std::string> stable_markers;
};


/// SVG text of the layout picture of `result`, computed from `capture`.
inline std::string layout_svg(const Capture& capture, const LayoutResult& result,
                              const SvgOptions& options = {}) {
  const int ha = options.horizontal_axis, va = options.vertical_axis;
  if (ha < 0 || ha > 2 || va < 0 || va > 2 || ha == va)
    throw invalid_input("svg.axes", "picture axes must be two different axes of 0 (x), 1 (y), 2 (z), got " +
                                        std::to_string(ha) + " and " + std::to_string(va));
  const int depth = 3 - ha - va;
  const double sv = options.flip_vertical ? -1 : 1;
  // One view: which axis goes right, and its sign.
  struct View {
    std::string name;
    int axis;
    double sign;
  };
  std::vector<View> views = {{"front", ha, options.flip_horizontal ? -1.0 : 1.0}};
  if (options.side_view) views.push_back({"side", depth, 1.0});

  // Every clustered marker at its region's rest frame, with its cluster and representative.
  struct Dot {
    Eigen::Vector3d p, rep;
    std::size_t colour, region;
    bool representative;
    std::string name;
  };
  std::vector<Dot> dots;
  std::size_t global_cluster = 0;
  for (std::size_t r = 0; r < result.regions.size(); ++r) {
    const RegionLayout& region = result.regions[r];
    for (const Cluster& c : region.clustering.clusters) {
      const Eigen::Vector3d rep = capture.point(region.rest_frame, region.marker_indices[std::size_t(c.representative)]);
      for (Index local : c.members)
        dots.push_back(Dot{capture.point(region.rest_frame, region.marker_indices[std::size_t(local)]), rep,
                           global_cluster, r, local == c.representative, region.markers[std::size_t(local)]});
      ++global_cluster;
    }
  }
  // The colour of each layout marker's cluster, for its twin.
  auto colour_of = [&](const std::string& name) {
    for (const Dot& d : dots)
      if (d.representative && d.name == name) return d.colour;
    return std::size_t(0);
  };
  std::vector<Eigen::Vector3d> stable;
  for (const auto& n : options.stable_markers) {
    const Index i = capture.find(n);
    if (i >= 0 && capture.frames() > 0) {
      Index f = result.regions.empty() ? 0 : result.regions.front().rest_frame;
      if (capture.present(f, i)) stable.push_back(capture.point(f, i));
    }
  }

  // Common scale: the largest extent of any view fits face_size_px.
  std::vector<Eigen::Vector2d> lo(views.size(), Eigen::Vector2d::Zero()), hi(views.size(), Eigen::Vector2d::Ones());
  auto project = [&](std::size_t v, const Eigen::Vector3d& q) {
    return Eigen::Vector2d(views[v].sign * q(views[v].axis), sv * q(va));
  };
  double extent = 1e-9;
  for (std::size_t v = 0; v < views.size(); ++v) {
    bool first = true;
    auto grow = [&](const Eigen::Vector3d& q) {
      const Eigen::Vector2d p = project(v, q);
      if (first) lo[v] = hi[v] = p;
      lo[v] = lo[v].cwiseMin(p);
      hi[v] = hi[v].cwiseMax(p);
      first = false;
    };
    for (const Dot& d : dots) grow(d.p);
    for (const auto& t : options.twins) grow(t.position);
    extent = std::max(extent, (hi[v] - lo[v]).maxCoeff());
  }
  const double margin = 40, face = options.face_size_px, scale = face / extent, gap = 50;
  std::vector<double> panel_x(views.size()), panel_w(views.size());
  double x = margin;
  for (std::size_t v = 0; v < views.size(); ++v) {
    panel_x[v] = x;
    panel_w[v] = (hi[v] - lo[v]).x() * scale;
    x += panel_w[v] + gap;
  }
  std::size_t longest = 44;
  for (const auto& r : result.regions) longest = std::max(longest, r.name.size() + 36);
  const double lx = x, legend_w = 20 + 7.0 * double(longest);
  const double top = margin + 30;
  double face_h = 0;
  for (std::size_t v = 0; v < views.size(); ++v) face_h = std::max(face_h, (hi[v] - lo[v]).y() * scale);
  const double width = lx + legend_w;
  const double height = std::max(face_h, 40.0 + 18.0 * double(result.regions.size() + 9)) + top + margin + 20;
  auto sx = [&](std::size_t v, const Eigen::Vector2d& p) { return panel_x[v] + (p.x() - lo[v].x()) * scale; };
  auto sy = [&](std::size_t v, const Eigen::Vector2d& p) { return top + 20 + (hi[v].y() - p.y()) * scale; };
  auto at = [&](std::size_t v, const Eigen::Vector3d& q) {
    const Eigen::Vector2d p = project(v, q);
    return "cx=\"" + detail::fmt(sx(v, p)) + "\" cy=\"" + detail::fmt(sy(v, p)) + "\"";
  };

  std::string s;
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + detail::fmt(width) + "\" height=\"" +
       detail::fmt(height) + "\" viewBox=\"0 0 " + detail::fmt(width) + " " + detail::fmt(height) +
       "\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  const std::string title = options.title.empty() ? "optimark layout" : options.title;
  s += "<text x=\"" + detail::fmt(margin) + "\" y=\"28\" font-size=\"18\" font-weight=\"bold\">" +
       detail::xml_escape(title) + "</text>\n";
  if (!options.credit.empty())
    s += "<text x=\"" + detail::fmt(margin) + "\" y=\"" + detail::fmt(height - 10) +
         "\" font-size=\"11\" fill=\"#555555\">" + detail::xml_escape(options.credit) + "</text>\n";

  for (std::size_t v = 0; v < views.size(); ++v) {
    const char axes[] = "xyz";
    s += "<g id=\"" + views[v].name + "-view\">\n";
    s += "<text x=\"" + detail::fmt(panel_x[v]) + "\" y=\"" + detail::fmt(top) + "\" font-size=\"13\" fill=\"#333333\">" +
         views[v].name + " view (" + (views[v].sign < 0 ? "-" : "+") + axes[views[v].axis] + " right, " +
         (sv < 0 ? "-" : "+") + axes[va] + " up)</text>\n";
    // Region outlines (front view only: in depth they overlap) and names.
    std::vector<std::vector<Eigen::Vector2d>> region_points(result.regions.size());
    for (const Dot& d : dots) region_points[d.region].push_back(project(v, d.p));
    if (v == 0) {
      s += "<g fill=\"none\" stroke=\"#888888\" stroke-width=\"1\" stroke-dasharray=\"5,4\">\n";
      for (const auto& pts : region_points) {
        const auto hull = detail::convex_hull(pts);
        if (hull.empty()) continue;
        std::string poly;
        for (const auto& p : hull) poly += detail::fmt(sx(v, p)) + "," + detail::fmt(sy(v, p)) + " ";
        s += "<polygon points=\"" + poly + "\"/>\n";
      }
      s += "</g>\n";
    }
    s += "<g stroke-width=\"1.2\" stroke-opacity=\"0.7\">\n";
    for (const Dot& d : dots)
      if (!d.representative) {
        const Eigen::Vector2d a = project(v, d.p), b = project(v, d.rep);
        s += "<line x1=\"" + detail::fmt(sx(v, a)) + "\" y1=\"" + detail::fmt(sy(v, a)) + "\" x2=\"" +
             detail::fmt(sx(v, b)) + "\" y2=\"" + detail::fmt(sy(v, b)) + "\" stroke=\"" +
             detail::cluster_colour(d.colour) + "\"/>\n";
      }
    s += "</g>\n<g>\n";
    for (const Dot& d : dots)
      if (!d.representative)
        s += "<circle " + at(v, d.p) + " r=\"4\" fill=\"" + detail::cluster_colour(d.colour) + "\"><title>" +
             detail::xml_escape(d.name) + "</title></circle>\n";
    s += "</g>\n<g stroke=\"#000000\" stroke-width=\"1.5\">\n";
    for (const Dot& d : dots)
      if (d.representative)
        s += "<circle " + at(v, d.p) + " r=\"8\" fill=\"" + detail::cluster_colour(d.colour) + "\"><title>" +
             detail::xml_escape(d.name) + " (layout marker)</title></circle>\n";
    s += "</g>\n<g fill=\"none\" stroke-width=\"2\" stroke-dasharray=\"3,2\">\n";
    for (const auto& t : options.twins)
      s += "<circle " + at(v, t.position) + " r=\"8\" stroke=\"" + detail::cluster_colour(colour_of(t.mirror_of)) +
           "\"><title>" + detail::xml_escape(t.name) + " (mirror of " + detail::xml_escape(t.mirror_of) +
           ")</title></circle>\n";
    s += "</g>\n<g fill=\"#000000\">\n";
    for (const auto& q : stable) {
      const Eigen::Vector2d p = project(v, q);
      s += "<rect x=\"" + detail::fmt(sx(v, p) - 3) + "\" y=\"" + detail::fmt(sy(v, p) - 3) +
           "\" width=\"6\" height=\"6\"/>\n";
    }
    s += "</g>\n";
    if (v == 0) {
      s += "<g font-size=\"12\" fill=\"#333333\" text-anchor=\"middle\">\n";
      for (std::size_t r = 0; r < region_points.size(); ++r) {
        if (region_points[r].empty()) continue;
        Eigen::Vector2d top_point = region_points[r].front(), mean = Eigen::Vector2d::Zero();
        for (const auto& p : region_points[r]) {
          mean += p;
          if (p.y() > top_point.y()) top_point = p;
        }
        mean /= double(region_points[r].size());
        s += "<text x=\"" + detail::fmt(sx(v, mean)) + "\" y=\"" + detail::fmt(sy(v, top_point) - 10) + "\">" +
             detail::xml_escape(result.regions[r].name) + "</text>\n";
      }
      s += "</g>\n";
    }
    s += "</g>\n";
  }

  // Legend.
  double ly = top + 20;
  Index dense = 0;
  for (const auto& r : result.regions) dense += Index(r.markers.size());
  auto line = [&](const std::string& text, double size, const std::string& extra = "") {
    s += "<text x=\"" + detail::fmt(lx) + "\" y=\"" + detail::fmt(ly) + "\" font-size=\"" + detail::fmt(size) +
         "\"" + extra + ">" + detail::xml_escape(text) + "</text>\n";
    ly += size + 6;
  };
  s += "<g id=\"legend\">\n";
  char buf[200];
  std::snprintf(buf, sizeof buf, "%zu layout markers from %lld", result.layout.size(), static_cast<long long>(dense));
  line(buf, 14, " font-weight=\"bold\"");
  if (!options.twins.empty()) line("+ " + std::to_string(options.twins.size()) + " mirrored twins", 12);
  std::snprintf(buf, sizeof buf, "refinement factor %.4g, %s, stride %lld", result.refinement,
                result.metric.c_str(), static_cast<long long>(result.parameters.stride));
  line(buf, 12);
  ly += 6;
  for (const auto& r : result.regions) {
    std::snprintf(buf, sizeof buf, "%s: %zu -> %zu markers (mean corr. %.3g)", r.name.c_str(), r.markers.size(),
                  r.clustering.clusters.size(), r.mean_correlation);
    line(buf, 12);
  }
  if (!result.excluded.empty()) line(std::to_string(result.excluded.size()) + " excluded (in no region)", 12);
  ly += 8;
  auto key = [&](const std::string& shape, const std::string& text) {
    s += shape + "\n<text x=\"" + detail::fmt(lx + 24) + "\" y=\"" + detail::fmt(ly + 4) + "\" font-size=\"12\">" +
         detail::xml_escape(text) + "</text>\n";
    ly += 22;
  };
  const std::string c = "cx=\"" + detail::fmt(lx + 8) + "\" cy=\"";
  key("<circle " + c + detail::fmt(ly) + "\" r=\"8\" fill=\"#cccccc\" stroke=\"#000000\" stroke-width=\"1.5\"/>",
      "layout marker (cluster representative)");
  key("<circle " + c + detail::fmt(ly) + "\" r=\"4\" fill=\"#cccccc\"/>", "dense marker, coloured by cluster");
  if (!options.twins.empty())
    key("<circle " + c + detail::fmt(ly) + "\" r=\"8\" fill=\"none\" stroke=\"#666666\" stroke-width=\"2\" stroke-dasharray=\"3,2\"/>",
        "mirrored twin");
  if (!stable.empty())
    key("<rect x=\"" + detail::fmt(lx + 5) + "\" y=\"" + detail::fmt(ly - 3) + "\" width=\"6\" height=\"6\" fill=\"#000000\"/>",
        "stabilisation marker");
  s += "</g>\n</svg>\n";
  return s;
}

}  // namespace optimark
