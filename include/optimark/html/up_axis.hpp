// Which way is up on the viewer's stage. Captures come in every frame: a Vicon or Maya scene
// has y up, a 4D face reconstructed in a camera's frame has y pointing down and z away from
// the camera. The page looks at the face from its front with its up axis up; `--up` names the
// axis (+x, -x, +y, -y, +z, -z), and without it the axis is chosen from the data (the rule
// below), and the page and the tool say which and why.
//
// The rule (choose_view). Rest positions: each marker's first present sample. The up axis is
// the axis of the largest rest extent (a face is taller than it is wide or deep; ties: y, then
// z, then x). Its sign: the end where the markers move most is down (the jaw and the mouth move,
// the forehead hardly does): with d_m each marker's largest displacement from its rest
// position, up points away from the displacement-weighted mean (+axis when that mean lies
// below the plain mean, -axis when above; + when nothing moves). The front, for a given up
// axis: the conventional depth axis (z for an x or y up, y for a z up; a half face, as the
// built-in capture, is narrower than deep, so extents do not tell), on the side the middle of
// the face bulges to (the markers within the middle half of the up and the third axis against
// all markers: the nose, the cheeks' curve) when that is clear, at least 5 % of the depth
// extent; else +. A 4D face in a camera's frame has its nose toward the camera, -z.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"

namespace optimark {
namespace html {

/// A signed axis: axis 0, 1, 2 (x, y, z) and sign +1 or -1.
struct SignedAxis {
  int axis = 1;
  int sign = 1;
  std::string name() const { return std::string(sign > 0 ? "+" : "-") + char('x' + axis); }
};

/// "+x", "-x", ..., "-z" (a bare "x" is "+x"); throws invalid_input "html.up" otherwise.
inline SignedAxis parse_axis(const std::string& text) {
  SignedAxis a;
  std::string t = text;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
    a.sign = t[0] == '-' ? -1 : 1;
    t = t.substr(1);
  }
  if (t.size() != 1 || t[0] < 'x' || t[0] > 'z')
    throw invalid_input("html.up", "the up axis must be one of +x, -x, +y, -y, +z, -z (or auto), got '" + text + "'");
  a.axis = t[0] - 'x';
  return a;
}

/// How the stage is oriented: up, and for each possible up axis the front it gets.
struct View {
  SignedAxis up;
  bool automatic = true;  // chosen by the rule (else given)
  std::string reason;     // the rule's evidence, or "given"
  /// fronts[2 * axis + (sign < 0)]: the front for that up axis (the rule's second half).
  std::array<SignedAxis, 6> fronts;
  SignedAxis front() const { return fronts[std::size_t(2 * up.axis + (up.sign < 0 ? 1 : 0))]; }
};

/// The view of markers at rest positions `rest` [M, 3] (NaN rows: never present, ignored), each
/// moving at most `moved` [M] mm from there (empty: no motion known), by the rule at the top;
/// `up` = "auto" or an axis (parse_axis).
inline View choose_view(const Eigen::MatrixXd& rest, const Eigen::VectorXd& moved, const std::string& up = "auto") {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo, mean = Eigen::Vector3d::Zero(),
                  wmean = Eigen::Vector3d::Zero();
  double count = 0, weight = 0;
  for (Index m = 0; m < rest.rows(); ++m) {
    const Eigen::Vector3d p = rest.row(m).transpose();
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p), mean += p, count += 1;
    const double w = m < moved.size() && std::isfinite(moved(m)) ? moved(m) : 0.0;
    wmean += w * p, weight += w;
  }
  View v;
  if (count == 0) {
    v.reason = "no marker present: +y";
    for (int k = 0; k < 6; ++k) v.fronts[std::size_t(k)] = SignedAxis{k / 2 == 2 ? 1 : 2, 1};
    v.up = SignedAxis{1, 1};
    return v;
  }
  mean /= count;
  const Eigen::Vector3d extent = hi - lo;
  // Fronts, for every up axis: the conventional depth axis (z for an x or y up, y for a z up),
  // toward the bulge of the middle when it is clear (5 % of the depth extent), else +.
  for (int axis = 0; axis < 3; ++axis) {
    const int depth = axis == 2 ? 1 : 2, across = 3 - axis - depth;
    double mid = 0, n = 0;
    for (Index m = 0; m < rest.rows(); ++m) {
      const Eigen::Vector3d p = rest.row(m).transpose();
      if (!p.allFinite()) continue;
      const auto central = [&](int k) { return std::abs(p(k) - (lo(k) + hi(k)) / 2) <= extent(k) / 4; };
      if (central(axis) && central(across)) mid += p(depth), n += 1;
    }
    const double bulge = n > 0 && extent(depth) > 0 ? (mid / n - mean(depth)) / extent(depth) : 0.0;
    const int sign = bulge <= -0.05 ? -1 : 1;
    v.fronts[std::size_t(2 * axis)] = v.fronts[std::size_t(2 * axis + 1)] = SignedAxis{depth, sign};
  }
  if (up != "auto") {
    v.up = parse_axis(up);
    v.automatic = false;
    v.reason = "given";
    return v;
  }
  int axis = 1;  // ties: y, then z, then x
  for (int k : {2, 0})
    if (extent(k) > extent(axis)) axis = k;
  char buf[200];
  if (weight > 0) {
    wmean /= weight;
    const int sign = wmean(axis) <= mean(axis) ? 1 : -1;
    std::snprintf(buf, sizeof buf,
                  "the largest extent is along %c (%.0f mm); the markers that move most lie toward %c%c, taken as down",
                  char('x' + axis), extent(axis), sign > 0 ? '-' : '+', char('x' + axis));
    v.up = SignedAxis{axis, sign};
  } else {
    std::snprintf(buf, sizeof buf, "the largest extent is along %c (%.0f mm); no motion to tell down from up: +%c",
                  char('x' + axis), extent(axis), char('x' + axis));
    v.up = SignedAxis{axis, 1};
  }
  v.reason = buf;
  return v;
}

/// choose_view on a capture: each marker's first present sample, and its largest distance from
/// it over the frames.
inline View choose_view(const Capture& c, const std::string& up = "auto") {
  Eigen::MatrixXd rest = Eigen::MatrixXd::Constant(c.markers(), 3, std::numeric_limits<double>::quiet_NaN());
  Eigen::VectorXd moved = Eigen::VectorXd::Zero(c.markers());
  for (Index m = 0; m < c.markers(); ++m) {
    bool found = false;
    for (Index t = 0; t < c.frames(); ++t) {
      if (!c.present(t, m)) continue;
      const Eigen::Vector3d p = c.point(t, m);
      if (!found) rest.row(m) = p.transpose(), found = true;
      moved(m) = std::max(moved(m), (p - rest.row(m).transpose()).norm());
    }
  }
  return choose_view(rest, moved, up);
}

/// The page's view (view_json) in words, for a log: "up +y, front +z (why)".
inline std::string view_text(const nlohmann::ordered_json& view) {
  return "up " + view["up"].get<std::string>() + ", front " + view["front"].get<std::string>() + " (" +
         view["reason"].get<std::string>() + ")";
}

/// The view as the page's data: {"up", "front", "automatic", "reason", "fronts": {axis: front}}.
inline nlohmann::ordered_json view_json(const View& v) {
  nlohmann::ordered_json fronts = nlohmann::ordered_json::object();
  for (int k = 0; k < 6; ++k) fronts[SignedAxis{k / 2, k % 2 ? -1 : 1}.name()] = v.fronts[std::size_t(k)].name();
  return {{"up", v.up.name()}, {"front", v.front().name()}, {"automatic", v.automatic}, {"reason", v.reason},
          {"fronts", fronts}};
}

}  // namespace html
}  // namespace optimark
