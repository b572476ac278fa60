// Driving a mesh (method.md "Region of main influence and driving a mesh"): every layout
// marker's joint translates by that marker's displacement from its rest frame,
//     v(t) = v_rest + sum_k w_k(v) (p_k(t) - p_k(t_0)).
//
// Data layout:
//   LayoutTracks::displacement  size = [T, 3*K], mm: column 3k + a = layout marker k's
//                               displacement along axis a from its rest frame t_0, per frame.
//   DrivenSequence::positions   one [V, 3] matrix (mm) per exported frame.
//
// Missing samples (NaN): a marker missing at frame t holds its last present displacement
// (zero before its first present sample). A mirrored twin's displacement is its original's,
// reflected: H d with H = I - 2 n n^T (n the symmetry plane's unit normal).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "influence.hpp"
#include "mirror.hpp"
#include "../sample.hpp"
#include "../types.hpp"
#include "sequence.hpp"

namespace optimark {

struct LayoutTracks {
  std::vector<std::string> markers;  // size = [K]
  Eigen::MatrixXd displacement;      // size = [T, 3K], mm
  double frame_rate = 60;            // Hz
  Index frames() const { return displacement.rows(); }
};

/// Displacements of the layout markers of `clusters` (their names, rest frames and mirror_of)
/// over `capture`. Throws "influence.foreign_layout" when a marker is not in the capture,
/// "influence.no_plane" for a twin without `plane`, "drive.missing_rest" when a marker is
/// missing at its rest frame.
inline LayoutTracks layout_tracks(const Capture& capture, const std::vector<LayoutCluster>& clusters,
                                  const SymmetryPlane* plane = nullptr) {
  LayoutTracks tr;
  tr.frame_rate = capture.frame_rate;
  const Index k = Index(clusters.size()), t = capture.frames();
  tr.displacement.setZero(t, 3 * k);
  for (Index j = 0; j < k; ++j) {
    const LayoutCluster& c = clusters[std::size_t(j)];
    tr.markers.push_back(c.marker);
    const bool twin = !c.mirror_of.empty();
    const std::string& source = twin ? c.mirror_of : c.marker;
    const Index m = capture.find(source);
    if (m < 0)
      throw invalid_input("influence.foreign_layout", "layout JSON from a different capture: layout marker '" + source +
                                                          "' is not in capture '" + capture.source + "'");
    if (twin && plane == nullptr)
      throw invalid_input("influence.no_plane", "layout marker '" + c.marker + "' mirrors '" + c.mirror_of +
                                                    "' but no symmetry plane is given");
    if (c.rest_frame < 0 || c.rest_frame >= t || !capture.present(c.rest_frame, m))
      throw invalid_input("drive.missing_rest", "layout marker '" + source + "' has no sample at its rest frame " +
                                                    std::to_string(c.rest_frame));
    const Eigen::Vector3d rest = capture.point(c.rest_frame, m);
    Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
    if (twin) h -= 2 * plane->normal * plane->normal.transpose();
    Eigen::Vector3d last = Eigen::Vector3d::Zero();
    for (Index f = 0; f < t; ++f) {
      if (capture.present(f, m)) last = h * (capture.point(f, m) - rest);
      tr.displacement.block<1, 3>(f, 3 * j) = last.transpose();
    }
  }
  return tr;
}

namespace detail {
/// Column of each weights marker in `tracks` (by name); throws "drive.marker" when absent.
inline std::vector<Index> track_columns(const InfluenceWeights& w, const LayoutTracks& tracks) {
  std::vector<Index> col;
  for (const std::string& n : w.markers) {
    Index c = -1;
    for (std::size_t j = 0; j < tracks.markers.size(); ++j)
      if (tracks.markers[j] == n) c = Index(j);
    if (c < 0) throw invalid_input("drive.marker", "weights name layout marker '" + n + "', which the layout does not have");
    col.push_back(c);
  }
  return col;
}

inline void check_drive(const Eigen::MatrixXd& rest, const InfluenceWeights& w, const LayoutTracks& tracks,
                        const std::vector<Index>& frames) {
  if (rest.cols() != 3 || rest.rows() != w.vertices())
    throw invalid_input("drive.size", "the mesh has " + std::to_string(rest.rows()) + " vertices, the weights " +
                                          std::to_string(w.vertices()));
  for (Index f : frames)
    if (f < 0 || f >= tracks.frames())
      throw invalid_input("drive.frame", "frame " + std::to_string(f) + " outside the capture's [0, " +
                                             std::to_string(tracks.frames()) + ")");
}
}  // namespace detail

/// Deforms `rest` (size = [V, 3], mm) at each of `frames` (capture frames) by the formula at
/// the top of this header. Weights and tracks are matched by marker name.
inline DrivenSequence drive(const Eigen::MatrixXd& rest, const InfluenceWeights& weights, const LayoutTracks& tracks,
                            const std::vector<Index>& frames) {
  detail::check_drive(rest, weights, tracks, frames);
  const std::vector<Index> col = detail::track_columns(weights, tracks);
  const Index k = Index(col.size());
  DrivenSequence out;
  out.frames = frames;
  out.frame_rate = tracks.frame_rate;
  Eigen::MatrixXd d(k, 3);
  for (Index f : frames) {
    for (Index j = 0; j < k; ++j) d.row(j) = tracks.displacement.block<1, 3>(f, 3 * col[std::size_t(j)]);
    out.positions.push_back(rest + weights.weights * d);
  }
  return out;
}

/// The definition, vertex by vertex and marker by marker (the reference drive() is tested against).
inline DrivenSequence drive_naive(const Eigen::MatrixXd& rest, const InfluenceWeights& weights,
                                  const LayoutTracks& tracks, const std::vector<Index>& frames) {
  detail::check_drive(rest, weights, tracks, frames);
  const std::vector<Index> col = detail::track_columns(weights, tracks);
  DrivenSequence out;
  out.frames = frames;
  out.frame_rate = tracks.frame_rate;
  const Eigen::MatrixXd w = Eigen::MatrixXd(weights.weights);
  for (Index f : frames) {
    Eigen::MatrixXd p = rest;
    for (Index v = 0; v < rest.rows(); ++v)
      for (Index j = 0; j < w.cols(); ++j)
        for (Index a = 0; a < 3; ++a) p(v, a) += w(v, j) * tracks.displacement(f, 3 * col[std::size_t(j)] + a);
    out.positions.push_back(std::move(p));
  }
  return out;
}

/// Frames 0, stride, 2*stride, ... below `frames` (at most `max_frames` of them when > 0).
inline std::vector<Index> every_nth_frame(Index frames, Index stride, Index max_frames = 0) {
  require_stride(stride);
  std::vector<Index> out;
  for (Index f = 0; f < frames && (max_frames <= 0 || Index(out.size()) < max_frames); f += stride) out.push_back(f);
  return out;
}

}  // namespace optimark
