// Evidence: how well a K-marker layout reconstructs the dense motion, and the layouts to
// compare it with. Protocol steps in order:
//   eval/protocol.hpp         steps 1-3: frames, displacements, blocks (EvaluationData)
//   eval/statistics.hpp       step 5: RMSE, mean, p95, max, per region
//   eval/linear_map.hpp       step 4b: the ridge-regularised linear map, held out
//   eval/influence_error.hpp  step 4a: the paper's direct mapping through influence weights
//   eval/gram_cv.hpp          the same 4b error from per-block Gram matrices (fast selection)
//   eval/nested.hpp           every layout chosen again without its test block
//   eval/baselines.hpp        random, farthest-point, k-medoids, QR-pivoting layouts
//   eval/greedy.hpp           greedy forward selection on the held-out error
//   eval/units.hpp            selection units: a marker, or a left/right pair
//   eval/constraints.hpp      what a layout must respect: fixed, forbidden, region minimums, pairs
//   eval/optimizer.hpp        the conditional-variance optimiser: greedy + exchange, constraints
//   eval/method.hpp           the seam: LayoutMethod::choose(training, K, constraints)
//   eval/methods.hpp          the built-in methods behind it (seed, baselines, greedy, variance)
//   eval/model_selection.hpp  optimized: the candidate of least inner cross-validated error
//   eval/registry.hpp         the methods by name (make_method)
//   eval/comparison.hpp       methods compared at several K, plain and nested; the recommendation
#pragma once

#include "eval/baselines.hpp"
#include "eval/comparison.hpp"
#include "eval/constraints.hpp"
#include "eval/fold_error.hpp"
#include "eval/gram_cv.hpp"
#include "eval/greedy.hpp"
#include "eval/influence_error.hpp"
#include "eval/linear_map.hpp"
#include "eval/method.hpp"
#include "eval/methods.hpp"
#include "eval/model_selection.hpp"
#include "eval/nested.hpp"
#include "eval/optimizer.hpp"
#include "eval/protocol.hpp"
#include "eval/registry.hpp"
#include "eval/statistics.hpp"
#include "eval/units.hpp"
