// The driving seam: one linear model from the layout markers' displacements to every vertex's,
//     u(t) = c + d(t) W,
// whatever fitted it (rig/fit_rig.hpp: the paper's influence weights, evaluate's ridge map, or a
// per-vertex sparse ridge).
//
// Data layout:
//   d(t)     size = [3K], mm: column 3k + a = layout marker k's displacement along axis a from
//            its rest frame (a row of LayoutTracks::displacement).
//   W        size = [3K, 3V], sparse (column-major): column 3v + b holds vertex v's coordinate b
//            as a combination of the 3K marker axes; row 3k + a is the morph target of marker
//            k's axis a (every vertex's displacement per 1 mm of it). Dimensionless (mm / mm).
//   c        size = [3V], mm: the displacement at d = 0 (the fitted intercept; 0 for influence).
//   rest     size = [V, 3], mm: the vertices' rest positions; the driven vertex v at frame t is
//            rest(v) + u(t)[3v .. 3v + 2].
// A mirrored twin is an input like any other: its track is its original's reflected
// (layout_tracks), so a model never needs to know which inputs are twins.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "drive.hpp"
#include "influence.hpp"
#include "sequence.hpp"

namespace optimark {

/// What a model was fitted on and how well it reconstructs what it did not see.
struct DrivingFit {
  std::string source;             // the dense capture ("built-in", a path)
  Index capture_frames = 0;       // frames in the capture
  std::vector<Index> frames;      // the capture frames fitted on (every stride-th, complete); frames[0] = rest
  Index stride = 1;               // every stride-th frame was sampled
  Index folds = 0;                // contiguous blocks of the inner cross-validation (0: none, influence)
  Index dense_markers = 0;        // dense markers the vertices' motion came from
  std::string vertices = "dense markers";  // "dense markers", "mesh (one to one)", "mesh (interpolated)"
  std::vector<double> ridge_candidates;    // relative ridges tried (linear, sparse)
  std::vector<double> ridge_rmse_mm;       // their cross-validated vertex RMSE (mm), same order
  /// Held-out errors: for linear and sparse each block's frames reconstructed by the model
  /// fitted on the other blocks at the chosen ridge; for influence (nothing fitted) every frame.
  double rmse_mm = std::numeric_limits<double>::quiet_NaN();       // vertex RMSE, 3D distance
  double edge_rmse_mm = std::numeric_limits<double>::quiet_NaN();  // edge-vector RMSE (rig/edges.hpp)
  Index edges = 0;                                                 // edges measured
  std::string edges_from;  // "mesh" or "k nearest dense neighbours (k = N)"
};

/// A driving model (see the top of this header).
struct DrivingModel {
  std::string model;                    // "influence", "linear" or "sparse"
  std::vector<std::string> markers;     // size = [K]: the layout markers, input order
  Eigen::MatrixXd marker_rest;          // size = [K, 3], mm: their rest positions (may be empty)
  Eigen::MatrixXd rest;                 // size = [V, 3], mm
  Eigen::RowVectorXd offset;            // c, size = [3V], mm
  Eigen::SparseMatrix<double> weights;  // W, size = [3K, 3V]
  double ridge = 0;                     // the relative ridge chosen (linear, sparse; 0 for influence)
  Index max_markers = 0;                // sparse: at most this many markers per vertex; else 0
  /// The rig file's weight unit: a morph weight of 1 is this many mm of marker displacement
  /// (rig --weight-unit: 1 = mm, 10 = cm). It changes only the file's scale (targets x unit,
  /// weights / unit), so that a face whose markers move more than 10 mm stays inside
  /// Blender's shape-key range of -10..10. default = 1.
  double weight_unit_mm = 1;
  DrivingFit fit;

  Index marker_count() const { return Index(markers.size()); }
  Index vertices() const { return rest.rows(); }

  /// Every vertex's displacement, size = [T, 3V] mm, for marker displacements `d` (size =
  /// [T, 3K] mm): c + d W per row.
  template <typename Derived>
  Eigen::MatrixXd displacements(const Eigen::MatrixBase<Derived>& d) const {
    check();
    if (d.cols() != 3 * marker_count())
      throw invalid_input("rig.size", "marker displacements have " + std::to_string(d.cols()) + " columns, the rig " +
                                          std::to_string(3 * marker_count()) + " (3 per marker)");
    // (W^T d^T)^T: a sparse-times-dense product in Eigen's fixed order (deterministic).
    Eigen::MatrixXd u = (weights.transpose() * d.template cast<double>().transpose()).transpose();
    u.rowwise() += offset;
    return u;
  }

  /// The driven positions (size = [V, 3], mm) at one row of marker displacements (size = [3K]).
  template <typename Derived>
  Eigen::MatrixXd positions(const Eigen::MatrixBase<Derived>& d) const {
    const Eigen::MatrixXd u = displacements(d.derived().template cast<double>().reshaped(1, d.size()));
    Eigen::MatrixXd p = rest;
    for (Index v = 0; v < p.rows(); ++v)
      for (Index b = 0; b < 3; ++b) p(v, b) += u(0, 3 * v + b);
    return p;
  }

  /// Sizes agree (internal invariant of a model built by this library or read from a file).
  void check() const {
    const Index k = marker_count(), v = vertices();
    if (rest.cols() != 3 || offset.size() != 3 * v || weights.rows() != 3 * k || weights.cols() != 3 * v)
      throw invalid_input("rig.size", "a rig of " + std::to_string(k) + " markers and " + std::to_string(v) +
                                          " vertices needs W [" + std::to_string(3 * k) + ", " + std::to_string(3 * v) +
                                          "] and c [" + std::to_string(3 * v) + "], got W [" +
                                          std::to_string(weights.rows()) + ", " + std::to_string(weights.cols()) +
                                          "] and c [" + std::to_string(offset.size()) + "]");
    if (!(weight_unit_mm > 0) || !std::isfinite(weight_unit_mm))
      throw invalid_input("rig.weight_unit", "a rig's weight unit must be a positive number of mm, got " +
                                                 std::to_string(weight_unit_mm));
  }
};

/// The paper's direct mapping as a driving model: W(3k + a, 3v + a) = w_k(v) for every axis a,
/// c = 0, so that rest(v) + u(t) is drive()'s v_rest + sum_k w_k(v) d_k(t). `rest` size = [V, 3].
inline DrivingModel influence_driving_model(const InfluenceWeights& w, const Eigen::MatrixXd& rest) {
  if (rest.cols() != 3 || rest.rows() != w.vertices())
    throw invalid_input("rig.size", "the influence weights are for " + std::to_string(w.vertices()) +
                                        " vertices, the rest positions " + std::to_string(rest.rows()));
  DrivingModel m;
  m.model = "influence";
  m.markers = w.markers;
  m.rest = rest;
  m.offset = Eigen::RowVectorXd::Zero(3 * rest.rows());
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(std::size_t(3 * w.weights.nonZeros()));
  for (Index v = 0; v < w.weights.outerSize(); ++v)
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(w.weights, v); it; ++it)
      for (Index a = 0; a < 3; ++a) t.emplace_back(3 * it.col() + a, 3 * v + a, it.value());
  m.weights.resize(3 * Index(w.markers.size()), 3 * rest.rows());
  m.weights.setFromTriplets(t.begin(), t.end());
  return m;
}

/// The layout markers' displacements over a capture recorded with them (a performance): the
/// columns of `markers` found by name in any column order (other markers ignored), each
/// marker's displacement from its position at `rest_frame`; a missing sample holds the last
/// present displacement (zero before the first), as layout_tracks does. Throws
/// "drive.missing_marker" naming the first rig marker the capture lacks, "drive.rest_frame"
/// for a rest frame outside the capture, "drive.missing_rest" for a marker missing there.
inline LayoutTracks performance_tracks(const Capture& capture, const std::vector<std::string>& markers,
                                       Index rest_frame = 0) {
  const Index t = capture.frames(), k = Index(markers.size());
  if (rest_frame < 0 || rest_frame >= t)
    throw invalid_input("drive.rest_frame", "rest frame " + std::to_string(rest_frame) + " outside the capture's [0, " +
                                                std::to_string(t) + ") frames ('" + capture.source + "')");
  const NameIndex index(capture.marker_names);
  LayoutTracks tr;
  tr.markers = markers;
  tr.frame_rate = capture.frame_rate;
  tr.displacement.setZero(t, 3 * k);
  for (Index j = 0; j < k; ++j) {
    const Index m = index.find(markers[std::size_t(j)]);
    if (m < 0)
      throw invalid_input("drive.missing_marker", "capture '" + capture.source + "' has no marker '" +
                                                      markers[std::size_t(j)] + "', which the rig is driven by (" +
                                                      std::to_string(k) + " markers)");
    if (!capture.present(rest_frame, m))
      throw invalid_input("drive.missing_rest", "marker '" + markers[std::size_t(j)] + "' has no sample at the rest frame " +
                                                    std::to_string(rest_frame) + " (choose another with --rest-frame)");
    const Eigen::Vector3d rest = capture.point(rest_frame, m);
    Eigen::Vector3d last = Eigen::Vector3d::Zero();
    for (Index f = 0; f < t; ++f) {
      if (capture.present(f, m)) last = capture.point(f, m) - rest;
      tr.displacement.block<1, 3>(f, 3 * j) = last.transpose();
    }
  }
  return tr;
}

/// The model driven at `frames` (capture frames) of `tracks`, whose markers are matched to the
/// model's by name: positions rest + c + d(t) W, one [V, 3] per frame (mm). Throws
/// "drive.marker" when the tracks lack a model marker, "drive.frame" for a frame outside them.
inline DrivenSequence drive(const DrivingModel& model, const LayoutTracks& tracks, const std::vector<Index>& frames) {
  model.check();
  const NameIndex index(tracks.markers);
  const Index k = model.marker_count();
  Eigen::MatrixXd d(Index(frames.size()), 3 * k);
  for (Index j = 0; j < k; ++j) {
    const Index c = index.find(model.markers[std::size_t(j)]);
    if (c < 0)
      throw invalid_input("drive.marker", "the rig is driven by marker '" + model.markers[std::size_t(j)] +
                                              "', which the tracks do not have");
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (frames[i] < 0 || frames[i] >= tracks.frames())
        throw invalid_input("drive.frame", "frame " + std::to_string(frames[i]) + " outside the capture's [0, " +
                                               std::to_string(tracks.frames()) + ")");
      d.block<1, 3>(Index(i), 3 * j) = tracks.displacement.block<1, 3>(frames[i], 3 * c);
    }
  }
  const Eigen::MatrixXd u = model.displacements(d);
  DrivenSequence out;
  out.frames = frames;
  out.frame_rate = tracks.frame_rate;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    Eigen::MatrixXd p = model.rest;
    for (Index v = 0; v < p.rows(); ++v)
      for (Index b = 0; b < 3; ++b) p(v, b) += u(Index(i), 3 * v + b);
    out.positions.push_back(std::move(p));
  }
  return out;
}

}  // namespace optimark
