// Head stabilisation (method.md "Head motion"): a rigid least-squares alignment (rotation +
// translation, Kabsch) of every frame to the rest frame, on a set of stable markers — chosen
// by name, or automatically as the most rigid set. A pre-processing step before sampling;
// explicit and reported.
//
// Automatic choice (the rule). A marker's rest position is its position at the first frame
// where it is present. Its candidate partners are its `neighbours` nearest markers at those
// rest positions (default 64), together with every marker at exactly the distance of the last
// of them (so ties never depend on the search order); markers never present have none. For
// every marker and candidate, the spread (standard deviation) of their 3D distance over the
// frames where both are present; a marker's non-rigidity is the mean of its `auto_count - 1`
// smallest spreads (how rigidly it holds to its best nearby partners); the stable set is the
// `auto_count` markers with the lowest non-rigidity (ties: capture order), listed in name order
// (the fit sums over them in that order, so columns permuted give the same bits). A rigid group of
// that size scores 0 whatever the rest of the face does. Skin over bone (forehead, nose
// bridge, temples) keeps its distances; skin over the jaw and lips does not.
// With neighbours = 0, or >= markers - 1, every other marker is a candidate: the all-pairs
// rule of earlier versions, O(m^2 T) time and O(m^2) memory (6 min 55 s and 13 GB at 35,709
// markers x 67 frames); it is kept as the reference the neighbour rule is tested against
// (tests/clean/stabilize.cpp). The neighbour rule costs O(m log m) for the search plus
// O(m k T) for the spreads, O(m k) memory. A non-rigidity under the neighbour rule is never
// lower than under the all-pairs rule (fewer candidates); the two choose the same set when
// each chosen marker's best partners lie among its nearest neighbours, as rigid skin over
// bone does (measured on the built-in capture and the AnimFace takes: docs/limits.md).
//
// The nearest-neighbour search uses nanoflann (Debian libnanoflann-dev, header-only) when
// <nanoflann.hpp> is on the include path; without it, a brute-force search over the rest
// positions gives the same candidate sets (O(m^2) distance evaluations at one pose, O(m)
// memory per query: about 2 s at 35,000 markers), so nanoflann is an optional dependency that
// makes the search fast, never one that changes a result. Define OPTIMARK_NO_NANOFLANN to
// force the fallback.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>   // determinant() in rigid_fit
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"

#if !defined(OPTIMARK_NO_NANOFLANN) && __has_include(<nanoflann.hpp>)
#include <nanoflann.hpp>
#define OPTIMARK_HAS_NANOFLANN 1
#else
#define OPTIMARK_HAS_NANOFLANN 0
#endif

namespace optimark {

struct StabilizeOptions {
  /// Markers to align on, by name; empty = choose automatically (see above).
  std::vector<std::string> markers;
  /// Automatic choice: how many markers (>= 3). default = 0: a quarter of the markers, at
  /// least 4 and at most 12.
  Index auto_count = 0;
  /// Automatic choice: candidate partners per marker, its nearest markers at the rest pose
  /// (>= 0; see the rule above). 0 = all markers (the all-pairs rule: O(m^2) memory).
  /// default = 64 (the smallest power of two that chooses the all-pairs set on the built-in
  /// capture: 48 does, 32 does not; docs/limits.md).
  Index neighbours = 64;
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

/// The spread (population standard deviation, mm) of the 3D distance between markers i and j
/// over the frames where both are present; infinity when fewer than 2 such frames. Reads the
/// six coordinate columns directly (the capture is column-major: each is contiguous over the
/// frames); the distance is sqrt((dx^2 + dy^2) + dz^2), the order of Eigen's norm().
inline double distance_spread(const Capture& c, Index i, Index j) {
  const Index frames = c.frames();
  const double* xi = c.positions.data() + 3 * i * frames;
  const double* xj = c.positions.data() + 3 * j * frames;
  const double *yi = xi + frames, *zi = yi + frames, *yj = xj + frames, *zj = yj + frames;
  double s = 0, s2 = 0;
  Index n = 0;
  for (Index f = 0; f < frames; ++f) {
    if (!(std::isfinite(xi[f]) && std::isfinite(yi[f]) && std::isfinite(zi[f]) && std::isfinite(xj[f]) &&
          std::isfinite(yj[f]) && std::isfinite(zj[f])))
      continue;
    const double dx = xi[f] - xj[f], dy = yi[f] - yj[f], dz = zi[f] - zj[f];
    const double d = std::sqrt((dx * dx + dy * dy) + dz * dz);
    s += d;
    s2 += d * d;
    ++n;
  }
  return n > 1 ? std::sqrt(std::max(0.0, s2 / double(n) - (s / double(n)) * (s / double(n))))
               : std::numeric_limits<double>::infinity();
}

/// Mean of the `partners` smallest of `v` (reordered); infinity when `v` is empty.
inline double mean_of_smallest(std::vector<double>& v, Index partners) {
  if (v.empty()) return std::numeric_limits<double>::infinity();
  const std::size_t k = std::min(v.size(), std::size_t(std::max<Index>(partners, 1)));
  std::partial_sort(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  double sum = 0;
  for (std::size_t q = 0; q < k; ++q) sum += v[q];
  return sum / double(k);
}

/// Non-rigidity per marker under the all-pairs rule (neighbours = 0): every other marker a
/// candidate. The reference; O(m^2) memory.
inline std::vector<double> non_rigidity_all_pairs(const Capture& c, Index partners) {
  const Index m = c.markers();
  std::vector<std::vector<double>> spread(static_cast<std::size_t>(m));
  for (Index i = 0; i < m; ++i)
    for (Index j = i + 1; j < m; ++j) {
      const double sd = distance_spread(c, i, j);
      spread[std::size_t(i)].push_back(sd);
      spread[std::size_t(j)].push_back(sd);
    }
  std::vector<double> score(static_cast<std::size_t>(m));
  for (Index i = 0; i < m; ++i) score[std::size_t(i)] = mean_of_smallest(spread[std::size_t(i)], partners);
  return score;
}

/// Rest positions (the rule above): column i = marker i at its first present frame, size =
/// [3, m], mm; `present` lists the markers present in some frame, ascending.
inline Eigen::Matrix3Xd rest_positions(const Capture& c, std::vector<Index>& present) {
  Eigen::Matrix3Xd rest = Eigen::Matrix3Xd::Zero(3, c.markers());
  present.clear();
  for (Index i = 0; i < c.markers(); ++i)
    for (Index f = 0; f < c.frames(); ++f)
      if (c.present(f, i)) {
        rest.col(i) = c.point(f, i);
        present.push_back(i);
        break;
      }
  return rest;
}

/// Squared rest distance, written out so that both searches round it the same way.
inline double rest_distance2(const Eigen::Matrix3Xd& rest, Index i, Index j) {
  const double dx = rest(0, i) - rest(0, j), dy = rest(1, i) - rest(1, j), dz = rest(2, i) - rest(2, j);
  return dx * dx + dy * dy + dz * dz;
}

/// From candidates (a superset of marker i's k nearest others), the exact neighbour set of
/// the rule: the others whose squared rest distance is at most the k-th smallest; ascending.
inline std::vector<Index> nearest_from_candidates(const Eigen::Matrix3Xd& rest, Index i, std::vector<Index> candidates,
                                                  Index k) {
  candidates.erase(std::remove(candidates.begin(), candidates.end(), i), candidates.end());
  if (Index(candidates.size()) > k) {
    std::vector<double> d2;
    d2.reserve(candidates.size());
    for (Index j : candidates) d2.push_back(rest_distance2(rest, i, j));
    std::nth_element(d2.begin(), d2.begin() + std::ptrdiff_t(k - 1), d2.end());
    const double limit = d2[std::size_t(k - 1)];
    candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                    [&](Index j) { return rest_distance2(rest, i, j) > limit; }),
                     candidates.end());
  }
  std::sort(candidates.begin(), candidates.end());
  return candidates;
}

/// Each present marker's neighbour set (the rule above) by brute force: the definition, and
/// the search without nanoflann. O(m^2) distance evaluations, O(m) memory per query.
inline std::vector<std::vector<Index>> rest_neighbours_brute_force(const Capture& c, Index k) {
  std::vector<Index> present;
  const Eigen::Matrix3Xd rest = rest_positions(c, present);
  std::vector<std::vector<Index>> out(static_cast<std::size_t>(c.markers()));
  for (Index i : present) out[std::size_t(i)] = nearest_from_candidates(rest, i, present, k);
  return out;
}

#if OPTIMARK_HAS_NANOFLANN
/// nanoflann's view of the present markers' rest positions.
struct RestCloud {
  const Eigen::Matrix3Xd* rest;
  const std::vector<Index>* present;
  std::size_t kdtree_get_point_count() const { return present->size(); }
  double kdtree_get_pt(std::size_t p, std::size_t dim) const { return (*rest)(Index(dim), (*present)[p]); }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};
#endif

/// Each present marker's neighbour set (the rule above), through a k-d tree (nanoflann) when
/// available, else rest_neighbours_brute_force. The tree only proposes candidates: the k + 1
/// nearest (self included) give a radius, every marker within it (widened by a relative 1e-9
/// against the tree's own rounding) is a candidate (a radius search, unless the k + 9 nearest
/// already reach beyond it), and nearest_from_candidates applies the rule's exact arithmetic,
/// so the sets equal the brute-force ones, ties included.
inline std::vector<std::vector<Index>> rest_neighbours(const Capture& c, Index k) {
#if OPTIMARK_HAS_NANOFLANN
  std::vector<Index> present;
  const Eigen::Matrix3Xd rest = rest_positions(c, present);
  std::vector<std::vector<Index>> out(static_cast<std::size_t>(c.markers()));
  if (present.empty()) return out;
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, RestCloud>, RestCloud, 3,
                                                   std::size_t>;
  const RestCloud cloud{&rest, &present};
  const Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  // k + 1 nearest (self included) and a few more: when the last of them lies beyond the
  // radius, they already hold every candidate and the radius search is skipped.
  const std::size_t need = std::min(present.size(), std::size_t(k) + 1);
  const std::size_t want = std::min(present.size(), std::size_t(k) + 9);
  std::vector<std::size_t> idx(want);
  std::vector<double> d2(want);
  std::vector<std::pair<std::size_t, double>> within;
  std::vector<Index> candidates;
  for (Index i : present) {
    const double q[3] = {rest(0, i), rest(1, i), rest(2, i)};
    const std::size_t found = tree.knnSearch(q, want, idx.data(), d2.data());
    const double radius = d2[std::min(found, need) - 1] * (1 + 1e-9) + 1e-300;
    candidates.clear();
    if (found == present.size() || d2[found - 1] >= radius) {
      for (std::size_t r = 0; r < found; ++r) candidates.push_back(present[idx[r]]);
    } else {
      within.clear();
      tree.radiusSearch(q, radius, within, nanoflann::SearchParams(32, 0, false));
      for (const auto& w : within) candidates.push_back(present[w.first]);
    }
    out[std::size_t(i)] = nearest_from_candidates(rest, i, candidates, k);
  }
  return out;
#else
  return rest_neighbours_brute_force(c, k);
#endif
}

/// Non-rigidity per marker (the rule at the top) with `neighbours` candidate partners
/// (0 = all: non_rigidity_all_pairs). Each spread is computed with the smaller index first,
/// as the all-pairs rule does, so equal candidate sets give bitwise equal scores.
inline std::vector<double> non_rigidity(const Capture& c, Index partners, Index neighbours) {
  const Index m = c.markers();
  if (neighbours == 0 || neighbours >= m - 1) return non_rigidity_all_pairs(c, partners);
  const std::vector<std::vector<Index>> near = rest_neighbours(c, neighbours);
  // spread[i][q] = the spread of i and near[i][q]. A pair that is a neighbour both ways is
  // computed once: for j < i, i's list looks it up in j's (sorted) list.
  std::vector<std::vector<double>> spread(static_cast<std::size_t>(m));
  for (Index i = 0; i < m; ++i) {
    const auto& ni = near[std::size_t(i)];
    auto& si = spread[std::size_t(i)];
    si.resize(ni.size());
    for (std::size_t q = 0; q < ni.size(); ++q) {
      const Index j = ni[q];
      if (j < i) {
        const auto& nj = near[std::size_t(j)];
        const auto at = std::lower_bound(nj.begin(), nj.end(), i);
        if (at != nj.end() && *at == i) {
          si[q] = spread[std::size_t(j)][std::size_t(at - nj.begin())];
          continue;
        }
      }
      si[q] = distance_spread(c, std::min(i, j), std::max(i, j));
    }
  }
  std::vector<double> score(static_cast<std::size_t>(m));
  for (Index i = 0; i < m; ++i) score[std::size_t(i)] = mean_of_smallest(spread[std::size_t(i)], partners);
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

/// The automatic stable set (names, in name order), by the rule at the top of this header. `count`: the
/// set's size (0 = a quarter of the markers, at least 4 and at most 12); `neighbours`:
/// candidate partners per marker (0 = all pairs). defaults as in StabilizeOptions.
inline std::vector<std::string> most_rigid_markers(const Capture& capture, Index count = 0, Index neighbours = 64) {
  const Index m = capture.markers();
  if (count == 0) count = std::clamp<Index>(m / 4, 4, 12);
  if (count < 3 || count > m)
    throw invalid_input("stabilize.count", "automatic stabilisation needs 3 to " + std::to_string(m) +
                                               " markers, asked for " + std::to_string(count));
  if (neighbours < 0)
    throw invalid_input("stabilize.neighbours", "automatic stabilisation: neighbours must be 0 (all pairs) or a "
                                                "marker count, got " + std::to_string(neighbours));
  const std::vector<double> score = detail::non_rigidity(capture, count - 1, neighbours);
  std::vector<Index> order(static_cast<std::size_t>(m));
  std::iota(order.begin(), order.end(), Index(0));
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return score[std::size_t(a)] < score[std::size_t(b)]; });
  std::vector<std::string> names;
  for (auto it = order.begin(); it != order.begin() + count; ++it) names.push_back(capture.marker_names[std::size_t(*it)]);
  // In name order: the set, its report and the rigid fit (which sums over it in this order)
  // are then the same whatever order the capture lists its markers in, so that two exports of
  // one take, columns permuted, are stabilised to the same bits (pooled by name, by_input.hpp).
  std::sort(names.begin(), names.end());
  return names;
}

/// Rigidly aligns every frame of `capture` to its rest frame on the stable markers.
inline StabilizeResult stabilize(const Capture& capture, const StabilizeOptions& options = {}) {
  validate_capture(capture);
  StabilizeResult out;
  StabilizeReport& rep = out.report;
  rep.automatic = options.markers.empty();
  rep.markers = rep.automatic ? most_rigid_markers(capture, options.auto_count, options.neighbours) : options.markers;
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
