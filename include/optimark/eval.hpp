// Evidence, stage 1 of 3: how a layout is judged. The protocol's data and the held-out errors
// of a given layout (select/ chooses layouts, compare/ puts methods side by side). In order:
//   eval/protocol.hpp         steps 1-3: frames, displacements, blocks (EvaluationData), the
//                             dense and frame-space forms
//   eval/statistics.hpp       step 5: RMSE, mean, p95, max, per region
//   eval/linear_map.hpp       step 4b: the ridge-regularised linear map, held out
//   eval/influence_error.hpp  step 4a: the paper's direct mapping through influence weights
//   eval/gram_cv.hpp          the same 4b error from per-block Gram matrices (dense form)
//   eval/fold_error.hpp       one block's 4b error in either form (frame space: the frame Gram)
//   eval/nested.hpp           every layout chosen again without its test block
//   eval/marker_error.hpp     each marker's held-out error (where a layout fails)
//   eval/driving_error.hpp    every driving rig (influence, linear, sparse) held out, with the edge error
#pragma once

#include "eval/driving_error.hpp"
#include "eval/fold_error.hpp"
#include "eval/gram_cv.hpp"
#include "eval/influence_error.hpp"
#include "eval/linear_map.hpp"
#include "eval/marker_error.hpp"
#include "eval/nested.hpp"
#include "eval/protocol.hpp"
#include "eval/statistics.hpp"
