// The layout picture (the paper's figures 6 and 10): a front view of the face, every dense
// marker a dot coloured by its cluster, a thin line to its representative, representatives
// drawn larger and outlined, each region's outline (convex hull) and name, and a legend with
// the counts and the refinement factor. Plain SVG 1.1, no scripts, deterministic bytes.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "errors.hpp"
#include "layout.hpp"
#include "types.hpp"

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
};

namespace detail {

inline std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

inline std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default:
        // Control bytes are not allowed in XML 1.0.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t') out += '?';
        else out += c;
    }
  }
  return out;
}

/// Distinct colours for consecutive clusters: golden-angle hues, alternating lightness.
inline std::string cluster_colour(std::size_t k) {
  const double h = std::fmod(double(k) * 137.507764, 360.0);
  const double s = 0.70, l = (k % 2 == 0) ? 0.45 : 0.60;
  const double c = (1 - std::fabs(2 * l - 1)) * s, hp = h / 60.0;
  const double x = c * (1 - std::fabs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1) { r = c; g = x; }
  else if (hp < 2) { r = x; g = c; }
  else if (hp < 3) { g = c; b = x; }
  else if (hp < 4) { g = x; b = c; }
  else if (hp < 5) { r = x; b = c; }
  else { r = c; b = x; }
  const double m = l - c / 2;
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", int(std::lround((r + m) * 255)),
                int(std::lround((g + m) * 255)), int(std::lround((b + m) * 255)));
  return buf;
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, of 2D points.
inline std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace detail

/// SVG text of the layout picture of `result`, computed from `capture`.
inline std::string layout_svg(const Capture& capture, const LayoutResult& result,
                              const SvgOptions& options = {}) {
  const int ha = options.horizontal_axis, va = options.vertical_axis;
  if (ha < 0 || ha > 2 || va < 0 || va > 2 || ha == va)
    throw invalid_input("svg.axes", "picture axes must be two different axes of 0 (x), 1 (y), 2 (z), got " +
                                        std::to_string(ha) + " and " + std::to_string(va));
  // Rest positions of every clustered marker, projected.
  struct Dot {
    Eigen::Vector2d p;
    std::size_t colour;
    bool representative;
    Eigen::Vector2d rep;
    std::string name;
  };
  std::vector<Dot> dots;
  std::vector<std::vector<Eigen::Vector2d>> region_points(result.regions.size());
  std::size_t global_cluster = 0;
  auto project = [&](const Eigen::Vector3d& q) {
    return Eigen::Vector2d((options.flip_horizontal ? -1 : 1) * q(ha), (options.flip_vertical ? -1 : 1) * q(va));
  };
  for (std::size_t r = 0; r < result.regions.size(); ++r) {
    const RegionLayout& region = result.regions[r];
    for (const Cluster& c : region.clustering.clusters) {
      const Eigen::Vector2d rep =
          project(capture.point(region.rest_frame, region.marker_indices[std::size_t(c.representative)]));
      for (Index local : c.members) {
        const Eigen::Vector2d p = project(capture.point(region.rest_frame, region.marker_indices[std::size_t(local)]));
        dots.push_back(Dot{p, global_cluster, local == c.representative, rep, region.markers[std::size_t(local)]});
        region_points[r].push_back(p);
      }
      ++global_cluster;
    }
  }
  Eigen::Vector2d lo(0, 0), hi(1, 1);
  if (!dots.empty()) {
    lo = hi = dots.front().p;
    for (const Dot& d : dots) {
      lo = lo.cwiseMin(d.p);
      hi = hi.cwiseMax(d.p);
    }
  }
  // Legend width from its longest line (about 7 px per character at 12 px).
  std::size_t longest = 40;
  for (const auto& r : result.regions) longest = std::max(longest, r.name.size() + 36);
  const double margin = 40, face = options.face_size_px, legend_w = 20 + 7.0 * double(longest);
  const Eigen::Vector2d extent = (hi - lo).cwiseMax(1e-9);
  const double scale = face / std::max(extent.x(), extent.y());
  const double width = face + 2 * margin + legend_w;
  const double height = std::max(face, 40.0 + 18.0 * double(result.regions.size() + 6)) + 2 * margin + 30;
  auto sx = [&](const Eigen::Vector2d& p) {
    return margin + (p.x() - lo.x()) * scale + (face - extent.x() * scale) / 2;
  };
  auto sy = [&](const Eigen::Vector2d& p) {
    return margin + 30 + (hi.y() - p.y()) * scale + (face - extent.y() * scale) / 2;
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
  // Region outlines and names.
  s += "<g id=\"regions\" fill=\"none\" stroke=\"#888888\" stroke-width=\"1\" stroke-dasharray=\"5,4\">\n";
  for (std::size_t r = 0; r < region_points.size(); ++r) {
    const auto hull = detail::convex_hull(region_points[r]);
    if (hull.empty()) continue;
    std::string pts;
    for (const auto& p : hull) pts += detail::fmt(sx(p)) + "," + detail::fmt(sy(p)) + " ";
    s += "<polygon points=\"" + pts + "\"/>\n";
  }
  s += "</g>\n<g id=\"links\" stroke-width=\"1.2\" stroke-opacity=\"0.7\">\n";
  for (const Dot& d : dots)
    if (!d.representative)
      s += "<line x1=\"" + detail::fmt(sx(d.p)) + "\" y1=\"" + detail::fmt(sy(d.p)) + "\" x2=\"" +
           detail::fmt(sx(d.rep)) + "\" y2=\"" + detail::fmt(sy(d.rep)) + "\" stroke=\"" +
           detail::cluster_colour(d.colour) + "\"/>\n";
  s += "</g>\n<g id=\"markers\">\n";
  for (const Dot& d : dots)
    if (!d.representative)
      s += "<circle cx=\"" + detail::fmt(sx(d.p)) + "\" cy=\"" + detail::fmt(sy(d.p)) + "\" r=\"4\" fill=\"" +
           detail::cluster_colour(d.colour) + "\"><title>" + detail::xml_escape(d.name) + "</title></circle>\n";
  s += "</g>\n<g id=\"layout\" stroke=\"#000000\" stroke-width=\"1.5\">\n";
  for (const Dot& d : dots)
    if (d.representative)
      s += "<circle cx=\"" + detail::fmt(sx(d.p)) + "\" cy=\"" + detail::fmt(sy(d.p)) + "\" r=\"8\" fill=\"" +
           detail::cluster_colour(d.colour) + "\"><title>" + detail::xml_escape(d.name) +
           " (layout marker)</title></circle>\n";
  s += "</g>\n<g id=\"region-labels\" font-size=\"12\" fill=\"#333333\" text-anchor=\"middle\">\n";
  for (std::size_t r = 0; r < region_points.size(); ++r) {
    if (region_points[r].empty()) continue;
    Eigen::Vector2d top = region_points[r].front(), mean = Eigen::Vector2d::Zero();
    for (const auto& p : region_points[r]) {
      mean += p;
      if (p.y() > top.y()) top = p;
    }
    mean /= double(region_points[r].size());
    s += "<text x=\"" + detail::fmt(sx(mean)) + "\" y=\"" + detail::fmt(sy(top) - 10) + "\">" +
         detail::xml_escape(result.regions[r].name) + "</text>\n";
  }
  s += "</g>\n";
  // Legend.
  const double lx = face + 2 * margin;
  double ly = margin + 40;
  Index dense = 0;
  for (const auto& r : result.regions) dense += Index(r.markers.size());
  auto line = [&](const std::string& text, double size, const std::string& extra = "") {
    s += "<text x=\"" + detail::fmt(lx) + "\" y=\"" + detail::fmt(ly) + "\" font-size=\"" + detail::fmt(size) +
         "\"" + extra + ">" + detail::xml_escape(text) + "</text>\n";
    ly += size + 6;
  };
  s += "<g id=\"legend\">\n";
  char buf[160];
  std::snprintf(buf, sizeof buf, "%zu layout markers from %lld", result.layout.size(), static_cast<long long>(dense));
  line(buf, 14, " font-weight=\"bold\"");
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
  s += "<circle cx=\"" + detail::fmt(lx + 8) + "\" cy=\"" + detail::fmt(ly) +
       "\" r=\"8\" fill=\"#cccccc\" stroke=\"#000000\" stroke-width=\"1.5\"/>\n";
  s += "<text x=\"" + detail::fmt(lx + 24) + "\" y=\"" + detail::fmt(ly + 4) +
       "\" font-size=\"12\">layout marker (cluster representative)</text>\n";
  ly += 22;
  s += "<circle cx=\"" + detail::fmt(lx + 8) + "\" cy=\"" + detail::fmt(ly) + "\" r=\"4\" fill=\"#cccccc\"/>\n";
  s += "<text x=\"" + detail::fmt(lx + 24) + "\" y=\"" + detail::fmt(ly + 4) +
       "\" font-size=\"12\">dense marker, coloured by cluster</text>\n";
  s += "</g>\n</svg>\n";
  return s;
}

}  // namespace optimark
