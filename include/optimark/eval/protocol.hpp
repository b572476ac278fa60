// Evaluation: how well a layout of K markers reconstructs the motion of every dense marker.
//
// The protocol (also written into the evaluate command's JSON "protocol"):
//   1. Frames: every `stride`-th frame (as in the layout, default 5), dropping frames where any
//      evaluated marker is missing (listwise). The first kept frame t_0 is the rest pose.
//      Evaluated markers: every marker of the region map (excluded markers are not), in region
//      order.
//   2. Displacements d_j(t) = p_j(t) - p_j(t_0) (mm), size = [N, 3M], column 3j + a.
//   3. k = `folds` (default 5) contiguous blocks of the kept frames (block b = rows
//      [b N / k, (b + 1) N / k)). For each block: fit on the other k - 1, test on it.
//   4. Reconstruction of every marker's displacement from the layout markers' displacements:
//      (a) influence (the paper's direct mapping, no fitting): d^_j(t) = sum_k w_k(x_j) d_k(t),
//          with the influence weights of rig/influence.hpp (WendlandC2, default radius) evaluated at
//          the dense markers' rest positions; each dense marker's cluster is the layout's own
//          (seed method) or, for layouts without clusters, the selected marker it correlates
//          with most (PearsonSum over the kept frames; the method's step-9 rule, face-wide).
//      (b) linear: the best linear map, least squares with an intercept and a ridge term,
//          per output coordinate over all 3K inputs, fitted on the training blocks:
//          B = argmin |Yc - Xc B|^2 + lambda |B|^2 (Xc, Yc centred on the training means),
//          lambda = ridge * trace(Xc^T Xc) / (3K), ridge default = 1e-6 (relative, so that it
//          does not depend on units or frame count); intercept = mean(Y) - mean(X) B.
//   5. Error = the 3D Euclidean distance |d^_j(t) - d_j(t)| (mm), over every test frame and
//      every evaluated marker (the layout markers included): RMSE, mean, 95th percentile
//      (linear interpolation between order statistics) and max, overall and per region.
// Marker selection (baselines.hpp, greedy.hpp, the seed layout) sees all kept frames; only the
// reconstruction map is held out. Nested (training_data, nested_linear): each block's layout
// is chosen again on the other blocks alone, so the test frames choose nothing; that is the
// honest error of a method that looks at the motion (greedy minimises the plain one).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "../correlation.hpp"
#include "../errors.hpp"
#include "../fast/default_kernel.hpp"
#include "../regions.hpp"
#include "../sample.hpp"
#include "../types.hpp"

namespace optimark {

struct EvaluationProtocol {
  /// Use frames 0, stride, 2 stride, ... (>= 1). default = 5.
  Index stride = 5;
  /// Contiguous blocks for cross-validation (>= 2). default = 5.
  Index folds = 5;
  /// Relative ridge term of the linear map (>= 0). default = 1e-6.
  double ridge = 1e-6;
};

/// A capture prepared for evaluation (protocol steps 1-3).
struct EvaluationData {
  EvaluationProtocol protocol;
  std::vector<std::string> markers;  // size = [M]: evaluated markers, region order
  std::vector<Index> capture_index;  // size = [M]
  std::vector<Index> region;         // size = [M]: region number of each marker
  std::vector<std::string> regions;  // region names
  std::vector<Index> frames;         // size = [N]: kept capture frames; frames[0] = t_0
  Eigen::MatrixXd rest;              // size = [M, 3], mm: positions at t_0
  Eigen::MatrixXd displacement;      // size = [N, 3M], mm: column 3j + a
  std::vector<Index> fold_begin;     // size = [folds + 1]
  Eigen::MatrixXd similarity;        // size = [M, M]: PearsonSum R over the kept frames

  Index marker_count() const { return Index(markers.size()); }
  Index frame_count() const { return Index(frames.size()); }
  /// Index of `name` among the evaluated markers, or -1.
  Index find(const std::string& name) const {
    for (std::size_t i = 0; i < markers.size(); ++i)
      if (markers[i] == name) return Index(i);
    return -1;
  }
};

/// Protocol steps 1-3 on `capture` with `regions`. `kernel` computes the similarity's
/// covariances; default = DefaultKernel (SimdCovariance, 1 thread; SimdCovariance(threads)
/// for a team: the result is bitwise identical for any thread count).
template <typename Kernel = DefaultKernel>
EvaluationData prepare_evaluation(const Capture& capture, const RegionMap& regions,
                                  const EvaluationProtocol& protocol = {}, Kernel&& kernel = Kernel()) {
  require_stride(protocol.stride);
  if (protocol.folds < 2)
    throw invalid_input("evaluate.folds", "cross-validation needs at least 2 blocks, got " + std::to_string(protocol.folds));
  if (!(protocol.ridge >= 0) || !std::isfinite(protocol.ridge))
    throw invalid_input("evaluate.ridge", "the ridge term must be a finite number >= 0, got " + std::to_string(protocol.ridge));
  validate_capture(capture);
  const ResolvedRegions resolved = resolve_regions(capture, regions);
  EvaluationData e;
  e.protocol = protocol;
  ResolvedRegion all{"all evaluated markers", {}};
  for (std::size_t r = 0; r < resolved.regions.size(); ++r) {
    e.regions.push_back(resolved.regions[r].name);
    for (Index m : resolved.regions[r].markers) {
      all.markers.push_back(m);
      e.region.push_back(Index(r));
      e.capture_index.push_back(m);
      e.markers.push_back(capture.marker_names[std::size_t(m)]);
    }
  }
  const RegionSample<double> s = sample_region<double>(capture, all, protocol.stride);
  const Index n = s.frame_count(), m = s.marker_count();
  if (n < protocol.folds * 2)
    throw invalid_input("evaluate.too_few_frames",
                        std::to_string(n) + " usable frame(s) (stride " + std::to_string(protocol.stride) +
                            ", frames with a missing marker dropped) for " + std::to_string(protocol.folds) +
                            " blocks; at least " + std::to_string(2 * protocol.folds) + " are needed");
  e.frames = s.frames;
  e.rest.resize(m, 3);
  e.displacement.resize(n, 3 * m);
  for (Index j = 0; j < m; ++j)
    for (Index a = 0; a < 3; ++a) {
      e.rest(j, a) = s.axis[std::size_t(a)](0, j);
      e.displacement.col(3 * j + a) = s.axis[std::size_t(a)].col(j).array() - s.axis[std::size_t(a)](0, j);
    }
  for (Index b = 0; b <= protocol.folds; ++b) e.fold_begin.push_back(b * n / protocol.folds);
  e.similarity = correlation(s, PearsonSum{}, kernel);
  return e;
}

}  // namespace optimark
