// The influence picture (the paper's figure 11, main influence regions): a front view, every
// vertex (or dense marker) a dot coloured by its main influence (the layout marker with the
// largest weight; colours as in the layout picture, by layout order), its opacity the size of
// that weight (a vertex shared between clusters is paler), mesh faces filled with their first
// corner's colour, layout markers as large outlined dots with their names. Plain SVG 1.1,
// deterministic bytes.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../rig/influence.hpp"
#include "../rig/mesh.hpp"
#include "drawing.hpp"

namespace optimark {

struct InfluenceSvgOptions {
  int horizontal_axis = 0;  // capture axis drawn left to right (default x)
  int vertical_axis = 1;    // drawn bottom to top (default y)
  double size_px = 640;
  std::string title;        // default "optimark influence"
  std::string credit;
};

/// `vertices` size = [V, 3] mm (the weights' rows), `faces` optional (may be empty),
/// `markers` size = [K, 3] the layout markers' positions (the weights' columns).
inline std::string influence_svg(const Eigen::MatrixXd& vertices, const std::vector<MeshFace>& faces,
                                 const InfluenceWeights& w, const Eigen::MatrixXd& markers,
                                 const InfluenceSvgOptions& o = {}) {
  const int ha = o.horizontal_axis, va = o.vertical_axis;
  if (ha < 0 || ha > 2 || va < 0 || va > 2 || ha == va)
    throw invalid_input("svg.axes", "picture axes must be two different axes of 0, 1, 2");
  if (vertices.rows() != w.vertices() || markers.rows() != Index(w.markers.size()))
    throw invalid_input("svg.size", "influence picture: " + std::to_string(vertices.rows()) + " vertices and " +
                                        std::to_string(markers.rows()) + " markers for weights [" +
                                        std::to_string(w.vertices()) + ", " + std::to_string(w.markers.size()) + "]");
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  const auto grow = [&](const Eigen::MatrixXd& p) {
    for (Index i = 0; i < p.rows(); ++i) {
      x0 = std::min(x0, p(i, ha));
      x1 = std::max(x1, p(i, ha));
      y0 = std::min(y0, p(i, va));
      y1 = std::max(y1, p(i, va));
    }
  };
  grow(vertices);
  grow(markers);
  const double span = std::max({x1 - x0, y1 - y0, 1e-9}), margin = 40, top = 50;
  const double scale = (o.size_px - 2 * margin) / span;
  const auto X = [&](double v) { return margin + (v - x0) * scale; };
  const auto Y = [&](double v) { return top + (y1 - v) * scale; };
  using detail::fmt;
  const double height = top + (y1 - y0) * scale + margin;
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fmt(o.size_px) + "\" height=\"" + fmt(height) +
       "\" viewBox=\"0 0 " + fmt(o.size_px) + " " + fmt(height) + "\" font-family=\"sans-serif\">\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  s += "<text x=\"" + fmt(margin) + "\" y=\"20\" font-size=\"15\">" +
       detail::xml_escape(o.title.empty() ? "optimark influence" : o.title) + " (main influence, kernel " +
       detail::xml_escape(w.kernel) + ", radius " + fmt(w.radius_mm) + " mm)</text>\n";
  if (!o.credit.empty())
    s += "<text x=\"" + fmt(margin) + "\" y=\"36\" font-size=\"10\" fill=\"#555555\">" + detail::xml_escape(o.credit) +
         "</text>\n";
  std::vector<Index> main(std::size_t(w.vertices()));
  std::vector<double> top_w(std::size_t(w.vertices()));
  for (Index v = 0; v < w.vertices(); ++v) {
    main[std::size_t(v)] = w.main_influence(v);
    top_w[std::size_t(v)] = main[std::size_t(v)] >= 0 ? w.weights.coeff(v, main[std::size_t(v)]) : 0;
  }
  for (const MeshFace& f : faces) {
    if (f.vertex.empty()) continue;
    std::string pts;
    for (Index v : f.vertex) pts += (pts.empty() ? "" : " ") + fmt(X(vertices(v, ha))) + "," + fmt(Y(vertices(v, va)));
    const Index k = main[std::size_t(f.vertex[0])];
    s += "<polygon points=\"" + pts + "\" fill=\"" + detail::cluster_colour(std::size_t(std::max<Index>(k, 0))) +
         "\" fill-opacity=\"" + fmt(0.15 + 0.6 * top_w[std::size_t(f.vertex[0])]) + "\" stroke=\"none\"/>\n";
  }
  const double r = faces.empty() ? 5 : 1.5;
  for (Index v = 0; v < vertices.rows(); ++v) {
    const Index k = main[std::size_t(v)];
    char op[16];
    std::snprintf(op, sizeof op, "%.2f", 0.25 + 0.75 * top_w[std::size_t(v)]);
    s += "<circle cx=\"" + fmt(X(vertices(v, ha))) + "\" cy=\"" + fmt(Y(vertices(v, va))) + "\" r=\"" + fmt(r) +
         "\" fill=\"" + detail::cluster_colour(std::size_t(std::max<Index>(k, 0))) + "\" fill-opacity=\"" + op + "\"/>\n";
  }
  for (Index k = 0; k < markers.rows(); ++k) {
    s += "<circle cx=\"" + fmt(X(markers(k, ha))) + "\" cy=\"" + fmt(Y(markers(k, va))) + "\" r=\"7\" fill=\"" +
         detail::cluster_colour(std::size_t(k)) + "\" stroke=\"#000000\" stroke-width=\"1.5\"><title>" +
         detail::xml_escape(w.markers[std::size_t(k)]) + "</title></circle>\n";
    s += "<text x=\"" + fmt(X(markers(k, ha)) + 8) + "\" y=\"" + fmt(Y(markers(k, va)) - 6) +
         "\" font-size=\"8\" fill=\"#222222\">" + detail::xml_escape(w.markers[std::size_t(k)]) + "</text>\n";
  }
  s += "</svg>\n";
  return s;
}

}  // namespace optimark
