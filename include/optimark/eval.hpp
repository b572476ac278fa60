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
//   eval/optimizer.hpp        the layout optimiser: conditional-variance greedy + exchange, constraints
#pragma once

#include "eval/baselines.hpp"
#include "eval/gram_cv.hpp"
#include "eval/greedy.hpp"
#include "eval/influence_error.hpp"
#include "eval/linear_map.hpp"
#include "eval/nested.hpp"
#include "eval/optimizer.hpp"
#include "eval/protocol.hpp"
#include "eval/statistics.hpp"
#include "eval/units.hpp"
