// Evidence, stage 2 of 3: how markers are chosen. Every layout method of `evaluate` and
// `layout --method`, behind one seam, on the protocol's data (eval/):
//   select/method.hpp          the seam: LayoutMethod::choose(training, K, constraints)
//   select/units.hpp           selection units: a marker, or a left/right pair
//   select/constraints.hpp     what a layout must respect: fixed, forbidden, region minimums,
//                              pairs, a minimum spacing
//   select/random.hpp          the seeded generator of the random baseline
//   select/baselines.hpp       random, farthest-point, k-medoids (CLARA), QR-pivoting layouts
//   select/frame_cv.hpp        greedy's criterion in frame space (the kernel form)
//   select/greedy.hpp          greedy forward selection on the held-out error
//   select/optimizer.hpp       the conditional-variance optimiser: greedy + exchange, constraints
//   select/methods.hpp         the built-in methods behind the seam (seed, baselines, greedy, variance)
//   select/model_selection.hpp optimized: the candidate of least inner cross-validated error
//   select/registry.hpp        the methods by name (make_method)
//   select/method_layout.hpp   any method's layout as a LayoutResult (layout --method)
#pragma once

#include "select/baselines.hpp"
#include "select/constraints.hpp"
#include "select/frame_cv.hpp"
#include "select/greedy.hpp"
#include "select/method.hpp"
#include "select/method_layout.hpp"
#include "select/methods.hpp"
#include "select/model_selection.hpp"
#include "select/optimizer.hpp"
#include "select/random.hpp"
#include "select/registry.hpp"
#include "select/units.hpp"
