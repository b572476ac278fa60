// Nested evaluation: every layout chosen without its test block, so that the test frames
// choose nothing; the honest error of a method that looks at the motion.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "../correlation.hpp"
#include "../errors.hpp"
#include "../types.hpp"
#include "fold_error.hpp"
#include "gram_cv.hpp"
#include "influence_error.hpp"
#include "linear_map.hpp"
#include "protocol.hpp"
#include "statistics.hpp"

namespace optimark {

/// The inner blocks of a training set that pools one capture (leave-one-capture-out from two
/// captures, by_input.hpp): its frames cut into this many contiguous blocks, as the protocol
/// cuts one capture by default.
constexpr Index single_capture_inner_folds = 5;

// ---- nested evaluation: every layout chosen without its test block ---------------------------

/// Fold b's training frames (the kept frames outside block b) as an EvaluationData of their
/// own: the same markers, regions and rest pose (frame t_0, the reference of every
/// displacement), the displacement rows outside block b, the similarity recomputed on those
/// rows, and the other blocks as its folds - 1 blocks (so that greedy's inner
/// cross-validation runs on it too); pooled captures (by_input.hpp) keep those with rows left. Any method that chooses a layout from an EvaluationData
/// and runs on training_data(d, b) has never seen block b's motion.
/// training_data(d, b) with the blocks whose boundaries are `fold_begin` (size = [F + 1], from 0
/// to d's frames) instead of d's own: how an inner cross-validation (select/model_selection.hpp)
/// cuts its training data again without a copy of it.
/// Two pooled captures as the two blocks (leave-one-capture-out from two, by_input.hpp): the
/// training data is the other capture alone, and its blocks are its frames cut into
/// single_capture_inner_folds contiguous blocks (fewer when it keeps fewer than 2 frames per
/// block), as the protocol cuts one capture.
inline EvaluationData training_data(const EvaluationData& d, const std::vector<Index>& fold_begin, Index b) {
  const Index folds = Index(fold_begin.size()) - 1;
  const bool two_captures = folds == 2 && d.input_begin.size() == 3 && fold_begin == d.input_begin;
  if (b < 0 || b >= folds || (folds < 3 && !two_captures))
    throw invalid_input("evaluate.nested", "a nested evaluation needs at least 3 blocks (or 2 pooled captures) and a "
                                           "block in range, got block " +
                                               std::to_string(b) + " of " + std::to_string(folds));
  if (fold_begin.front() != 0 || fold_begin.back() != d.frame_count())
    throw invalid_input("evaluate.nested", "the blocks must span the " + std::to_string(d.frame_count()) +
                                               " frames, from 0 to the last");
  const Index b0 = fold_begin[std::size_t(b)], b1 = fold_begin[std::size_t(b + 1)];
  EvaluationData t;
  t.protocol = d.protocol;
  t.protocol.folds = folds - 1;
  t.markers = d.markers;
  t.capture_index = d.capture_index;
  t.region = d.region;
  t.regions = d.regions;
  t.rest = d.rest;
  t.frames.assign(d.frames.begin(), d.frames.begin() + b0);
  t.frames.insert(t.frames.end(), d.frames.begin() + b1, d.frames.end());
  t.displacement = detail::rows_outside(d.displacement, b0, b1);
  if (two_captures) {
    const Index n = t.frame_count(), inner = std::max<Index>(1, std::min<Index>(single_capture_inner_folds, n / 2));
    for (Index c = 0; c <= inner; ++c) t.fold_begin.push_back(c * n / inner);
    t.protocol.folds = inner;
  } else {
    for (Index c = 0; c <= folds; ++c)
      if (c != b + 1) t.fold_begin.push_back(fold_begin[std::size_t(c)] - (c > b ? b1 - b0 : 0));
  }
  // The captures (pooled, by_input.hpp) with rows left: each boundary moved past the cut rows.
  for (std::size_t c = 0; c + 1 < d.input_begin.size(); ++c) {
    const auto moved = [&](Index row) { return row < b0 ? row : row < b1 ? b0 : row - (b1 - b0); };
    const Index i0 = moved(d.input_begin[c]), i1 = moved(d.input_begin[c + 1]);
    if (i1 == i0) continue;
    if (t.input_begin.empty()) t.input_begin.push_back(i0);
    t.input_begin.push_back(i1);
    t.inputs.push_back(d.inputs[c]);
  }
  if (d.frame_space) {  // the column statistics of these rows, their block of the frame Gram
    t.frame_space = true;
    detail::frame_statistics_of_rows(t, d.frame_gram, b0, b1);
    return t;
  }
  // PearsonSum of the positions on these rows (a displacement is a position shifted by the
  // rest pose, which no correlation sees).
  RegionSample<double> s;
  s.markers = d.capture_index;
  s.frames = t.frames;
  s.sampled_frames = t.frame_count();
  const Index m = d.marker_count();
  for (Index a = 0; a < 3; ++a) {
    s.axis[std::size_t(a)].resize(t.frame_count(), m);
    for (Index j = 0; j < m; ++j)
      s.axis[std::size_t(a)].col(j) = t.displacement.col(3 * j + a).array() + d.rest(j, a);
  }
  t.similarity = correlation(s);
  return t;
}

inline EvaluationData training_data(const EvaluationData& d, Index b) { return training_data(d, d.fold_begin, b); }

/// What a nested evaluation gives: the cross-validated RMSE of the linear map (protocol 4b)
/// with block b's layout chosen without block b, and those layouts.
struct NestedEvaluation {
  double rmse = 0;                          // mm, over every block's test frames and every marker
  std::vector<std::vector<Index>> layouts;  // per block: the layout chosen without it
  /// mm, per block: over its test frames and every marker (nested_linear only). A capture whose
  /// blocks hold different expressions shows here which held-out motion the layouts miss: the
  /// total is sqrt(sum_b n_b block_rmse_b^2 / sum_b n_b), n_b the block's frames.
  std::vector<double> block_rmse;
};

/// The nested linear RMSE: `choose(b)` returns the layout of fold b (indices into d.markers),
/// chosen without block b (typically from training_data(d, b)); the linear map is fitted on
/// the other blocks and tested on b, as in evaluate_linear. `grams` = FoldErrors(d), computed
/// when null (pass it to share it across calls).
template <typename Choose>
NestedEvaluation nested_linear(const EvaluationData& d, Choose&& choose, const FoldErrors* grams = nullptr) {
  std::unique_ptr<FoldErrors> own;
  if (!grams) {
    own = std::make_unique<FoldErrors>(d);
    grams = own.get();
  }
  NestedEvaluation r;
  double sse = 0;
  for (Index b = 0; b < d.protocol.folds; ++b) {
    r.layouts.push_back(choose(b));
    detail::check_selection(d, r.layouts.back());
    const double block = grams->sse(r.layouts.back(), std::size_t(b));
    sse += block;
    r.block_rmse.push_back(std::sqrt(block / double(grams->count(std::size_t(b)) * d.marker_count())));
  }
  r.rmse = std::sqrt(sse / double(grams->total_count() * d.marker_count()));
  return r;
}

/// A layout with its clusters: `owner` gives each evaluated marker a position in `selected`
/// (the seed layout's own clusters, or assign_by_correlation).
struct ClusteredLayout {
  std::vector<Index> selected;
  std::vector<Index> owner;
  /// What the method reports of its choice, in its order (e.g. the seed method's refinement,
  /// the optimiser's objective): name, value. default = none.
  std::vector<std::pair<std::string, double>> details;
  /// Yes/no facts of the choice (e.g. "region_minimum_met"), in its order. default = none.
  std::vector<std::pair<std::string, bool>> flags;
  /// A line of text about the choice (e.g. which candidate inner cross-validation took).
  std::string note;
};

/// The nested influence RMSE (protocol 4a): `choose(b)` returns fold b's ClusteredLayout,
/// chosen without block b (clusters by training_data(d, b)'s correlation); its influence
/// weights (evaluation_influence, at the shared rest pose) reconstruct block b's frames. The
/// influence mapping fits nothing, so only the choice of markers and clusters is held out.
template <typename Choose, typename Kernel = WendlandC2>
NestedEvaluation nested_influence(const EvaluationData& d, Choose&& choose, const InfluenceParameters& p = {},
                                  Kernel kernel = {}) {
  NestedEvaluation r;
  double sse = 0;
  for (Index b = 0; b < d.protocol.folds; ++b) {
    const ClusteredLayout l = choose(b);
    const Eigen::MatrixXd w = evaluation_influence(d, l.selected, l.owner, p, kernel);
    const Index b0 = d.fold_begin[std::size_t(b)], b1 = d.fold_begin[std::size_t(b + 1)];
    sse += (d.displacement.middleRows(b0, b1 - b0) - detail::weighted_estimate(d, l.selected, w, b0, b1)).squaredNorm();
    r.layouts.push_back(l.selected);
  }
  r.rmse = std::sqrt(sse / double(d.frame_count() * d.marker_count()));
  return r;
}

}  // namespace optimark
