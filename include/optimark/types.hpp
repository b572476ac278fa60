// Core data types: a capture (marker trajectories) and a region map.
//
// Data layout, stated once here and repeated at every entry point:
//   Capture::positions   size = [T, 3*M], millimetres, column 3*m + a holds marker m's
//                        coordinate a (0 = x, 1 = y, 2 = z) over the T frames;
//                        NaN marks a missing sample (all three coordinates of it).
//   Capture::residuals   size = [T, M] or empty; the capture system's residual per sample
//                        (C3D: the 4th word), negative where the sample is missing.
// Column-major storage keeps each axis trajectory contiguous, which is what the
// correlation kernels read.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "errors.hpp"

namespace optimark {

using Index = Eigen::Index;

/// Dynamic column-major matrix of Scalar, the library's matrix type.
template <typename Scalar>
using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

/// Names to their positions for lookups in a loop: Capture::find and EvaluationData::find scan
/// every name, which over every marker of a 35,709-vertex mesh is 10^9 string comparisons (5 %
/// of `evaluate` once). Built once in O(M); a repeated name keeps its first position, as find().
class NameIndex {
 public:
  explicit NameIndex(const std::vector<std::string>& names) {
    at_.reserve(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) at_.emplace(names[i], static_cast<Index>(i));
  }
  /// Position of `name`, or -1.
  Index find(const std::string& name) const {
    const auto it = at_.find(name);
    return it == at_.end() ? -1 : it->second;
  }

 private:
  std::unordered_map<std::string, Index> at_;
};

/// Marker trajectories of one take.
struct Capture {
  /// Unique marker names, size M. The order is the marker order of every matrix below.
  std::vector<std::string> marker_names;
  /// size = [T, 3*M], mm; column 3*m+a = marker m, axis a; NaN = missing sample.
  Eigen::MatrixXd positions;
  /// Frames per second (Hz). default = 60.
  double frame_rate = 60.0;
  /// size = [T, M] or empty: residual per sample as the source stored it (optional).
  Eigen::MatrixXd residuals;
  /// Where the capture came from (a path, or "built-in"); used in messages and reports.
  std::string source;

  Index frames() const { return positions.rows(); }
  Index markers() const { return static_cast<Index>(marker_names.size()); }

  /// Position of marker m at frame t (mm). NaN components when missing.
  Eigen::Vector3d point(Index t, Index m) const {
    return positions.block<1, 3>(t, 3 * m).transpose();
  }
  /// True when marker m has a sample at frame t (all three coordinates finite).
  bool present(Index t, Index m) const {
    return std::isfinite(positions(t, 3 * m)) && std::isfinite(positions(t, 3 * m + 1)) &&
           std::isfinite(positions(t, 3 * m + 2));
  }
  /// Index of the marker called `name`, or -1.
  Index find(const std::string& name) const {
    for (std::size_t i = 0; i < marker_names.size(); ++i)
      if (marker_names[i] == name) return static_cast<Index>(i);
    return -1;
  }
};

/// One facial region: a name and its markers, in the order the method uses
/// (that order breaks ties, see docs/method.md step 8).
struct Region {
  std::string name;
  std::vector<std::string> markers;
};

/// Regions in their declared order (the output order). A marker belongs to at most one.
struct RegionMap {
  std::vector<Region> regions;

  /// One region called `name` holding every marker of `capture` in capture order.
  static RegionMap single(const Capture& capture, const std::string& name = "all") {
    RegionMap map;
    map.regions.push_back(Region{name, capture.marker_names});
    return map;
  }
};

/// Coordinates beyond +-1e12 mm (a million kilometres) are refused by validate_capture: no
/// capture volume is that large, and products of such values overflow a double's covariance
/// sums (1e200^2 = inf) into NaN correlations.
inline constexpr double max_coordinate_mm = 1e12;

/// Checks that a capture is well formed: names unique and non-empty, matrix sizes agree,
/// no infinities, coordinates within +-max_coordinate_mm. A sample with any NaN coordinate counts as missing (Capture::present).
/// Throws invalid_input naming the problem.
inline void validate_capture(const Capture& capture) {
  const Index m = capture.markers();
  if (capture.positions.cols() != 3 * m)
    throw invalid_input("capture.size", "capture '" + capture.source + "': positions has " +
                                            std::to_string(capture.positions.cols()) +
                                            " columns, expected 3 * " + std::to_string(m) +
                                            " markers = " + std::to_string(3 * m));
  if (capture.residuals.size() != 0 &&
      (capture.residuals.rows() != capture.frames() || capture.residuals.cols() != m))
    throw invalid_input("capture.size", "capture '" + capture.source + "': residuals is " +
                                            std::to_string(capture.residuals.rows()) + "x" +
                                            std::to_string(capture.residuals.cols()) +
                                            ", expected " + std::to_string(capture.frames()) +
                                            "x" + std::to_string(m));
  if (!(capture.frame_rate > 0) || !std::isfinite(capture.frame_rate))
    throw invalid_input("capture.frame_rate", "capture '" + capture.source +
                                                  "': frame rate must be a positive finite "
                                                  "number of Hz, got " +
                                                  std::to_string(capture.frame_rate));
  std::unordered_map<std::string, Index> seen;
  for (Index i = 0; i < m; ++i) {
    const std::string& name = capture.marker_names[static_cast<std::size_t>(i)];
    if (name.empty())
      throw invalid_input("capture.empty_name", "capture '" + capture.source + "': marker " +
                                                    std::to_string(i) + " has an empty name");
    auto ins = seen.emplace(name, i);
    if (!ins.second)
      throw invalid_input("capture.duplicate_name",
                          "capture '" + capture.source + "': marker name '" + name +
                              "' is used by markers " + std::to_string(ins.first->second) +
                              " and " + std::to_string(i));
  }
  // Column by column: the matrix is column-major, and a dense capture has 10^5 columns.
  for (Index c = 0; c < capture.positions.cols(); ++c)
    for (Index t = 0; t < capture.frames(); ++t) {
      const double v = capture.positions(t, c);
      if (std::isinf(v))
        throw invalid_input("capture.infinite",
                            "capture '" + capture.source + "': marker '" +
                                capture.marker_names[std::size_t(c / 3)] + "' frame " +
                                std::to_string(t) + " has an infinite coordinate");
      if (std::abs(v) > max_coordinate_mm)
        throw invalid_input("capture.out_of_range",
                            "capture '" + capture.source + "': marker '" +
                                capture.marker_names[std::size_t(c / 3)] + "' frame " +
                                std::to_string(t) + " has a coordinate of " + std::to_string(v) +
                                " mm, beyond +-1e12 mm (squares of such values overflow the "
                                "covariance; is the unit wrong?)");
    }
}

}  // namespace optimark
