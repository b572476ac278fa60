// Head stabilisation (method.md "Head motion"): a rigid least-squares alignment (rotation +
// translation, Kabsch) of every frame to the rest frame, on a set of stable markers — chosen
// by name, or automatically as the most rigid set. A pre-processing step before sampling;
// explicit and reported.
//
// Automatic choice (the rule): for every pair of markers, the spread (standard deviation) of
// their 3D distance over the frames where both are present; a marker's non-rigidity is the
// mean of its `auto_count - 1` smallest spreads (how rigidly it holds to its best partners);
// the stable set is the `auto_count` markers with the lowest non-rigidity (ties: capture
// order). A rigid group of that size scores 0 whatever the rest of the face does. Skin over bone (forehead, nose bridge,
// temples) keeps its distances; skin over the jaw and lips does not.
#pragma once

#include <Eigen/Core>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"

namespace optimark {

struct StabilizeOptions {
  /// Markers to align on, by name; empty = choose automatically (see above).
  std::vector<std::string> markers;
  /// Automatic choice: how many markers (>= 3). default = 0: a quarter of the markers, at
  /// least 4 and at most 12.
  Index auto_count = 0;
};

struct StabilizeReport {
  std::vector<std::string> markers;  // the stable set used
  bool automatic = false;
  Index rest_frame = 0;              // the frame aligned to (first with every stable marker)
  double rms_residual_mm = 0;        // RMS distance of aligned stable markers to their rest
  double max_residual_mm = 0;        //   positions, over all aligned frames
  Index frames_unaligned = 0;        // frames with < 3 stable markers: set missing (NaN)
};

struct StabilizeResult {
  Capture capture;  // the stabilised capture (same markers, frames and rate)
  StabilizeReport report;
};

namespace detail {

/// Non-rigidity score per marker (see the rule at the top): mean of its `partners` smallest
/// distance spreads.
inline std::vector<double> non_rigidity(const Capture& c, Index partners) {
  const Index m = c.markers(), t = c.frames();
  std::vector<std::vector<double>> spread(static_cast<std::size_t>(m));
  for (Index i = 0; i < m; ++i)
    for (Index j = i + 1; j < m; ++j) {
      double s = 0, s2 = 0;
      Index n = 0;
      for (Index f = 0; f < t; ++f) {
        if (!c.present(f, i) || !c.present(f, j)) continue;
        const double d = (c.point(f, i) - c.point(f, j)).norm();
        s += d;
        s2 += d * d;
        ++n;
      }
      const double sd = n > 1 ? std::sqrt(std::max(0.0, s2 / double(n) - (s / double(n)) * (s / double(n))))
                              : std::numeric_limits<double>::infinity();
      spread[std::size_t(i)].push_back(sd);
      spread[std::size_t(j)].push_back(sd);
    }
  std::vector<double> score(static_cast<std::size_t>(m));
  for (Index i = 0; i < m; ++i) {
    auto& v = spread[std::size_t(i)];
    if (v.empty()) {
      score[std::size_t(i)] = std::numeric_limits<double>::infinity();
      continue;
    }
    const std::size_t k = std::min(v.size(), std::size_t(std::max<Index>(partners, 1)));
    std::partial_sort(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    double sum = 0;
    for (std::size_t q = 0; q < k; ++q) sum += v[q];
    score[std::size_t(i)] = sum / double(k);
  }
  return score;
}

/// Rotation R and translation t minimising sum |R p_i + t - q_i|^2 (Kabsch, no reflection).
inline void rigid_fit(const Eigen::Matrix3Xd& p, const Eigen::Matrix3Xd& q, Eigen::Matrix3d& R, Eigen::Vector3d& t) {
  const Eigen::Vector3d cp = p.rowwise().mean(), cq = q.rowwise().mean();
  const Eigen::Matrix3d H = (p.colwise() - cp) * (q.colwise() - cq).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  R = svd.matrixV() * D * svd.matrixU().transpose();
  t = cq - R * cp;
}

}  // namespace detail

/// The automatic stable set (names), by the rule at the top of this header.
inline std::vector<std::string> most_rigid_markers(const Capture& capture, Index count = 0) {
  const Index m = capture.markers();
  if (count == 0) count = std::clamp<Index>(m / 4, 4, 12);
  if (count < 3 || count > m)
    throw invalid_input("stabilize.count", "automatic stabilisation needs 3 to " + std::to_string(m) +
                                               " markers, asked for " + std::to_string(count));
  const std::vector<double> score = detail::non_rigidity(capture, count - 1);
  std::vector<Index> order(static_cast<std::size_t>(m));
  std::iota(order.begin(), order.end(), Index(0));
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return score[std::size_t(a)] < score[std::size_t(b)]; });
  std::vector<Index> chosen(order.begin(), order.begin() + count);
  std::sort(chosen.begin(), chosen.end());
  std::vector<std::string> names;
  for (Index i : chosen) names.push_back(capture.marker_names[std::size_t(i)]);
  return names;
}

/// Rigidly aligns every frame of `capture` to its rest frame on the stable markers.
inline StabilizeResult stabilize(const Capture& capture, const StabilizeOptions& options = {}) {
  validate_capture(capture);
  StabilizeResult out;
  StabilizeReport& rep = out.report;
  rep.automatic = options.markers.empty();
  rep.markers = rep.automatic ? most_rigid_markers(capture, options.auto_count) : options.markers;
  if (rep.markers.size() < 3)
    throw invalid_input("stabilize.too_few_markers",
                        "stabilisation needs at least 3 markers, got " + std::to_string(rep.markers.size()));
  std::vector<Index> idx;
  for (const auto& n : rep.markers) {
    const Index i = capture.find(n);
    if (i < 0)
      throw invalid_input("stabilize.unknown_marker",
                          "stabilisation marker '" + n + "' is not in capture '" + capture.source + "'");
    if (std::find(idx.begin(), idx.end(), i) != idx.end())
      throw invalid_input("stabilize.duplicate_marker", "stabilisation marker '" + n + "' is named twice");
    idx.push_back(i);
  }
  rep.rest_frame = -1;
  for (Index f = 0; f < capture.frames() && rep.rest_frame < 0; ++f) {
    bool all = true;
    for (Index i : idx) all = all && capture.present(f, i);
    if (all) rep.rest_frame = f;
  }
  if (rep.rest_frame < 0)
    throw invalid_input("stabilize.no_rest_frame",
                        "no frame of capture '" + capture.source + "' has every stabilisation marker present");

  out.capture = capture;
  double sum2 = 0;
  Index count = 0;
  for (Index f = 0; f < capture.frames(); ++f) {
    std::vector<Index> here;
    for (Index i : idx)
      if (capture.present(f, i)) here.push_back(i);
    if (here.size() < 3) {
      out.capture.positions.row(f).setConstant(std::numeric_limits<double>::quiet_NaN());
      ++rep.frames_unaligned;
      continue;
    }
    Eigen::Matrix3Xd p(3, Index(here.size())), q(3, Index(here.size()));
    for (std::size_t k = 0; k < here.size(); ++k) {
      p.col(Index(k)) = capture.point(f, here[k]);
      q.col(Index(k)) = capture.point(rep.rest_frame, here[k]);
    }
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    detail::rigid_fit(p, q, R, t);
    for (Index m = 0; m < capture.markers(); ++m)
      if (capture.present(f, m))
        out.capture.positions.block<1, 3>(f, 3 * m) = (R * capture.point(f, m) + t).transpose();
    for (std::size_t k = 0; k < here.size(); ++k) {
      const double r = (R * p.col(Index(k)) + t - q.col(Index(k))).norm();
      sum2 += r * r;
      rep.max_residual_mm = std::max(rep.max_residual_mm, r);
      ++count;
    }
  }
  rep.rms_residual_mm = count > 0 ? std::sqrt(sum2 / double(count)) : 0.0;
  return out;
}

}  // namespace optimark
