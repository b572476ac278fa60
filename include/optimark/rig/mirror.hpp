// Mirroring (method.md "Symmetry"): estimate the face's symmetry plane from the data and give
// every off-plane layout marker a mirrored twin.
//
// The plane, n . p = offset with |n| = 1, comes either
//   - from midline markers: a least-squares plane fit (n = the direction of least spread of
//     their rest positions), or
//   - from left/right name pairs: n = the mean direction from right to left twin, offset = the
//     mean of n . (midpoint of each pair).
// n is oriented so that its largest component is positive (deterministic).
//
// Name pairs (find_side_pairs): a name and the name with one side token swapped, when both are
// in the capture: tokens "Left"/"Right" first, then "L"/"R" (configurable). Examples:
// Leye_Up/Reye_Up, ForeHead_L/ForeHead_R, Mouth_UpL1/Mouth_UpR1, Chin_L1/Chin_R1.
//
// Twins (mirror_layout): every layout marker farther than `tolerance_mm` from the plane gets a
// twin at its reflection, named by the rule: the side-swapped name that is a capture marker
// (the real counterpart); else the name with a separated side token at its start or end
// swapped ("R_cheek" -> "L_cheek", "cheek_R" -> "cheek_L"; separators _ . - and space);
// else the name + "_mirror". Markers within the tolerance are midline markers, kept once.
// A twin whose name is already a layout marker is not added (that side was laid out itself).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../layout.hpp"
#include "../types.hpp"

namespace optimark {

struct SymmetryPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // unit
  double offset = 0;                                   // n . p = offset on the plane (mm)
  std::string method;                                  // "midline" or "pairs"
  Index markers_used = 0;
  double rms_mm = 0;  // midline: RMS distance of the midline markers to the plane; pairs: RMS
                      // distance between each reflected right marker and its left twin

  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p) - offset; }
  Eigen::Vector3d reflect(const Eigen::Vector3d& p) const { return p - 2 * signed_distance(p) * normal; }
};

struct SideTokens {
  std::vector<std::pair<std::string, std::string>> tokens = {{"Left", "Right"}, {"L", "R"}};
};

/// A left/right marker pair, as capture indices.
struct SidePair {
  Index left = -1, right = -1;
};

namespace detail {
inline void orient(Eigen::Vector3d& n) {
  Index k;
  n.cwiseAbs().maxCoeff(&k);
  if (n(k) < 0) n = -n;
}

/// The name with one occurrence of `from` replaced by `to`, trying occurrences left to right,
/// for which `exists` holds; "" when none.
template <typename Exists>
std::string swap_token(const std::string& name, const std::string& from, const std::string& to, Exists exists) {
  for (std::size_t p = name.find(from); p != std::string::npos; p = name.find(from, p + 1)) {
    std::string s = name;
    s.replace(p, from.size(), to);
    if (exists(s)) return s;
  }
  return "";
}

inline std::string side_swapped(const std::string& name, const SideTokens& tokens,
                                const std::function<bool(const std::string&)>& exists, bool* is_left = nullptr) {
  for (const auto& t : tokens.tokens) {
    std::string s = swap_token(name, t.first, t.second, exists);
    if (!s.empty()) {
      if (is_left) *is_left = true;
      return s;
    }
    s = swap_token(name, t.second, t.first, exists);
    if (!s.empty()) {
      if (is_left) *is_left = false;
      return s;
    }
  }
  return "";
}
}  // namespace detail

/// Left/right pairs of capture markers by the name rule above, in capture order of the left one.
inline std::vector<SidePair> find_side_pairs(const Capture& capture, const SideTokens& tokens = {}) {
  std::vector<SidePair> pairs;
  const auto exists = [&](const std::string& n) { return capture.find(n) >= 0; };
  for (Index i = 0; i < capture.markers(); ++i) {
    bool left = false;
    const std::string other = detail::side_swapped(capture.marker_names[std::size_t(i)], tokens, exists, &left);
    if (!other.empty() && left) pairs.push_back(SidePair{i, capture.find(other)});
  }
  return pairs;
}

/// Least-squares plane through the midline markers' positions at `frame` (>= 3 markers).
inline SymmetryPlane plane_from_midline(const Capture& capture, const std::vector<std::string>& midline, Index frame) {
  std::vector<Eigen::Vector3d> pts;
  for (const auto& n : midline) {
    const Index i = capture.find(n);
    if (i < 0) throw invalid_input("mirror.unknown_marker", "midline marker '" + n + "' is not in the capture");
    if (capture.present(frame, i)) pts.push_back(capture.point(frame, i));
  }
  if (pts.size() < 3)
    throw invalid_input("mirror.too_few_midline",
                        "a symmetry plane from midline markers needs 3 present at frame " + std::to_string(frame) +
                            ", found " + std::to_string(pts.size()));
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= double(pts.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) S += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
  SymmetryPlane plane;
  plane.normal = eig.eigenvectors().col(0).normalized();  // smallest eigenvalue first
  detail::orient(plane.normal);
  plane.offset = plane.normal.dot(c);
  plane.method = "midline";
  plane.markers_used = Index(pts.size());
  double s2 = 0;
  for (const auto& p : pts) s2 += plane.signed_distance(p) * plane.signed_distance(p);
  plane.rms_mm = std::sqrt(s2 / double(pts.size()));
  return plane;
}

/// RMS distance between each pair's reflected right marker and its left marker at `frame`.
inline double mirror_rms(const Capture& capture, const std::vector<SidePair>& pairs, const SymmetryPlane& plane,
                         Index frame) {
  double s2 = 0;
  Index n = 0;
  for (const auto& p : pairs)
    if (capture.present(frame, p.left) && capture.present(frame, p.right)) {
      s2 += (plane.reflect(capture.point(frame, p.right)) - capture.point(frame, p.left)).squaredNorm();
      ++n;
    }
  return n > 0 ? std::sqrt(s2 / double(n)) : 0.0;
}

/// The plane that maps right markers onto their left twins at `frame` (>= 2 pairs).
inline SymmetryPlane plane_from_pairs(const Capture& capture, const std::vector<SidePair>& pairs, Index frame) {
  Eigen::Vector3d dir = Eigen::Vector3d::Zero();
  Index n = 0;
  for (const auto& p : pairs)
    if (capture.present(frame, p.left) && capture.present(frame, p.right)) {
      const Eigen::Vector3d d = capture.point(frame, p.left) - capture.point(frame, p.right);
      if (d.norm() > 0) {
        dir += d.normalized();
        ++n;
      }
    }
  if (n < 2 || dir.norm() == 0)
    throw invalid_input("mirror.too_few_pairs", "a symmetry plane from left/right pairs needs 2 present at frame " +
                                                    std::to_string(frame) + ", found " + std::to_string(n));
  SymmetryPlane plane;
  plane.normal = dir.normalized();
  double off = 0;
  for (const auto& p : pairs)
    if (capture.present(frame, p.left) && capture.present(frame, p.right))
      off += plane.normal.dot((capture.point(frame, p.left) + capture.point(frame, p.right)) / 2);
  plane.offset = off / double(n);
  // Orient after the offset: flipping n flips the offset with it.
  const Eigen::Vector3d before = plane.normal;
  detail::orient(plane.normal);
  if (plane.normal != before) plane.offset = -plane.offset;
  plane.method = "pairs";
  plane.markers_used = 2 * n;
  plane.rms_mm = mirror_rms(capture, pairs, plane, frame);
  return plane;
}

/// A layout marker's mirrored twin.
struct MirroredMarker {
  std::string name;
  std::string region;
  std::string mirror_of;
  Eigen::Vector3d position;
};

/// Twins of the off-plane layout markers, by the naming rule at the top of this header.
inline std::vector<MirroredMarker> mirror_layout(const LayoutResult& result, const Capture& capture,
                                                 const SymmetryPlane& plane, double tolerance_mm = 3.0,
                                                 const SideTokens& tokens = {}) {
  if (!(tolerance_mm >= 0) || !std::isfinite(tolerance_mm))
    throw invalid_input("mirror.tolerance", "mirror tolerance must be a non-negative number of mm");
  std::vector<MirroredMarker> twins;
  const auto in_layout = [&](const std::string& n) {
    return std::any_of(result.layout.begin(), result.layout.end(), [&](const LayoutMarker& m) { return m.name == n; });
  };
  const auto in_capture = [&](const std::string& n) { return capture.find(n) >= 0; };
  const auto separated = [](const std::string& name, const std::string& from, const std::string& to) {
    const std::string seps = "_.- ";
    const std::size_t n = name.size(), k = from.size();
    if (n > k && name.compare(0, k, from) == 0 && seps.find(name[k]) != std::string::npos) return to + name.substr(k);
    if (n > k && name.compare(n - k, k, from) == 0 && seps.find(name[n - k - 1]) != std::string::npos)
      return name.substr(0, n - k) + to;
    return std::string();
  };
  for (const LayoutMarker& m : result.layout) {
    if (std::abs(plane.signed_distance(m.position)) <= tolerance_mm) continue;
    std::string name = detail::side_swapped(m.name, tokens, in_capture);
    for (const auto& t : tokens.tokens) {
      if (!name.empty()) break;
      name = separated(m.name, t.first, t.second);
      if (name.empty()) name = separated(m.name, t.second, t.first);
    }
    if (name.empty()) name = m.name + "_mirror";
    if (in_layout(name)) continue;
    twins.push_back(MirroredMarker{name, m.region, m.name, plane.reflect(m.position)});
  }
  return twins;
}

}  // namespace optimark
