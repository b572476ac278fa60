// The evaluation picture: reconstruction RMSE (mm) against the marker count K, one line per
// method; solid = the linear map, dashed = the influence mapping; random's spread over its
// draws as error bars (+- one standard deviation). Plain SVG 1.1, deterministic bytes.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "drawing.hpp"
#include "../types.hpp"

namespace optimark {

/// One point of a curve.
struct EvalPoint {
  double count = 0;             // K (the achieved count)
  double rmse_mm = 0;           // linear map
  double rmse_influence_mm = std::nan("");  // influence mapping (NaN: not drawn)
  double spread_mm = 0;         // +- error bar on rmse_mm (0: none)
};

struct EvalSeries {
  std::string method;
  std::vector<EvalPoint> points;
};

struct EvalSvgOptions {
  std::string title;   // default "Reconstruction error against marker count"
  std::string credit;  // data source; "; " starts a new line
  std::string linear_label = "linear map";            // legend of the solid lines
  std::string influence_label = "influence weights";  // legend of the dashed lines
  double width_px = 760, height_px = 480;
};

namespace detail {
inline double nice_step(double range, int ticks) {
  const double raw = range / ticks, p = std::pow(10.0, std::floor(std::log10(raw))), f = raw / p;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * p;
}
}  // namespace detail

inline std::string eval_svg(const std::vector<EvalSeries>& series, const EvalSvgOptions& o = {}) {
  if (series.empty()) throw invalid_input("svg.empty", "no evaluation series to draw");
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymax = 0;
  for (const auto& s : series)
    for (const auto& p : s.points) {
      xmin = std::min(xmin, p.count);
      xmax = std::max(xmax, p.count);
      ymax = std::max(ymax, p.rmse_mm + p.spread_mm);
      if (std::isfinite(p.rmse_influence_mm)) ymax = std::max(ymax, p.rmse_influence_mm);
    }
  if (!std::isfinite(xmin)) throw invalid_input("svg.empty", "no evaluation point to draw");
  if (xmax == xmin) {
    xmin -= 1;
    xmax += 1;
  }
  if (!(ymax > 0)) ymax = 1;
  const double ystep = detail::nice_step(ymax, 6);
  ymax = std::ceil(ymax / ystep) * ystep;
  // The credit, one line per "; "-separated part.
  std::vector<std::string> credit;
  for (std::size_t b = 0; b < o.credit.size();) {
    std::size_t e = o.credit.find("; ", b);
    if (e == std::string::npos) e = o.credit.size();
    credit.push_back(o.credit.substr(b, e - b));
    b = e + (e < o.credit.size() ? 2 : 0);
  }
  const double left = 70, right = 190, top = 44 + 13 * double(std::max<std::size_t>(credit.size(), 1)), bottom = 64;
  const double pw = o.width_px - left - right, ph = o.height_px - top - bottom;
  const auto X = [&](double c) { return left + (c - xmin) / (xmax - xmin) * pw; };
  const auto Y = [&](double v) { return top + ph - v / ymax * ph; };
  using detail::fmt;
  std::string s;
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fmt(o.width_px) + "\" height=\"" + fmt(o.height_px) +
       "\" viewBox=\"0 0 " + fmt(o.width_px) + " " + fmt(o.height_px) + "\" font-family=\"sans-serif\">\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  s += "<text x=\"" + fmt(left) + "\" y=\"22\" font-size=\"15\">" +
       detail::xml_escape(o.title.empty() ? "Reconstruction error against marker count" : o.title) + "</text>\n";
  for (std::size_t i = 0; i < credit.size(); ++i)
    s += "<text x=\"" + fmt(left) + "\" y=\"" + fmt(38 + 13 * double(i)) + "\" font-size=\"10\" fill=\"#555555\">" +
         detail::xml_escape(credit[i]) + "</text>\n";
  // Axes, grid, ticks.
  for (double v = 0; v <= ymax + ystep / 2; v += ystep) {
    s += "<line x1=\"" + fmt(left) + "\" y1=\"" + fmt(Y(v)) + "\" x2=\"" + fmt(left + pw) + "\" y2=\"" + fmt(Y(v)) +
         "\" stroke=\"#e4e4e4\"/>\n";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", std::round(v / ystep) * ystep);
    s += "<text x=\"" + fmt(left - 6) + "\" y=\"" + fmt(Y(v) + 4) + "\" font-size=\"11\" text-anchor=\"end\">" + buf +
         "</text>\n";
  }
  std::vector<double> xs;
  for (const auto& se : series)
    for (const auto& p : se.points) xs.push_back(p.count);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  for (double c : xs) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", c);
    s += "<line x1=\"" + fmt(X(c)) + "\" y1=\"" + fmt(top + ph) + "\" x2=\"" + fmt(X(c)) + "\" y2=\"" +
         fmt(top + ph + 5) + "\" stroke=\"#333333\"/>\n";
    s += "<text x=\"" + fmt(X(c)) + "\" y=\"" + fmt(top + ph + 18) + "\" font-size=\"11\" text-anchor=\"middle\">" +
         buf + "</text>\n";
  }
  s += "<rect x=\"" + fmt(left) + "\" y=\"" + fmt(top) + "\" width=\"" + fmt(pw) + "\" height=\"" + fmt(ph) +
       "\" fill=\"none\" stroke=\"#333333\"/>\n";
  s += "<text x=\"" + fmt(left + pw / 2) + "\" y=\"" + fmt(o.height_px - 18) +
       "\" font-size=\"12\" text-anchor=\"middle\">layout markers K</text>\n";
  s += "<text transform=\"translate(18," + fmt(top + ph / 2) +
       ") rotate(-90)\" font-size=\"12\" text-anchor=\"middle\">held-out RMSE (mm)</text>\n";
  // Curves.
  for (std::size_t i = 0; i < series.size(); ++i) {
    const std::string colour = detail::cluster_colour(i);
    std::vector<EvalPoint> pts = series[i].points;
    std::sort(pts.begin(), pts.end(), [](const EvalPoint& a, const EvalPoint& b) { return a.count < b.count; });
    std::string solid, dashed;
    for (const auto& p : pts) {
      solid += (solid.empty() ? "" : " ") + fmt(X(p.count)) + "," + fmt(Y(p.rmse_mm));
      if (std::isfinite(p.rmse_influence_mm))
        dashed += (dashed.empty() ? "" : " ") + fmt(X(p.count)) + "," + fmt(Y(p.rmse_influence_mm));
    }
    s += "<g>\n<title>" + detail::xml_escape(series[i].method) + "</title>\n";
    if (!dashed.empty())
      s += "<polyline points=\"" + dashed + "\" fill=\"none\" stroke=\"" + colour +
           "\" stroke-width=\"1.5\" stroke-dasharray=\"5,4\"/>\n";
    s += "<polyline points=\"" + solid + "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"2\"/>\n";
    for (const auto& p : pts) {
      if (p.spread_mm > 0)
        s += "<line x1=\"" + fmt(X(p.count)) + "\" y1=\"" + fmt(Y(p.rmse_mm - p.spread_mm)) + "\" x2=\"" +
             fmt(X(p.count)) + "\" y2=\"" + fmt(Y(p.rmse_mm + p.spread_mm)) + "\" stroke=\"" + colour + "\"/>\n";
      s += "<circle cx=\"" + fmt(X(p.count)) + "\" cy=\"" + fmt(Y(p.rmse_mm)) + "\" r=\"3.5\" fill=\"" + colour +
           "\"/>\n";
    }
    s += "</g>\n";
    const double ly = top + 14 + 20 * double(i);
    s += "<line x1=\"" + fmt(left + pw + 16) + "\" y1=\"" + fmt(ly) + "\" x2=\"" + fmt(left + pw + 40) + "\" y2=\"" +
         fmt(ly) + "\" stroke=\"" + colour + "\" stroke-width=\"2\"/>\n";
    s += "<text x=\"" + fmt(left + pw + 46) + "\" y=\"" + fmt(ly + 4) + "\" font-size=\"12\">" +
         detail::xml_escape(series[i].method) + "</text>\n";
  }
  const double ny = top + 14 + 20 * double(series.size()) + 10;
  s += "<text x=\"" + fmt(left + pw + 16) + "\" y=\"" + fmt(ny) +
       "\" font-size=\"10\" fill=\"#555555\">solid: " + detail::xml_escape(o.linear_label) + "</text>\n";
  s += "<text x=\"" + fmt(left + pw + 16) + "\" y=\"" + fmt(ny + 14) +
       "\" font-size=\"10\" fill=\"#555555\">dashed: " + detail::xml_escape(o.influence_label) + "</text>\n";
  s += "<text x=\"" + fmt(left + pw + 16) + "\" y=\"" + fmt(ny + 28) +
       "\" font-size=\"10\" fill=\"#555555\">bars: random +- 1 sd</text>\n";
  s += "</svg>\n";
  return s;
}

}  // namespace optimark
