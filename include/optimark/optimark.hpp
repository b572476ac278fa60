// optimark: optimized facial motion-capture marker layouts from a dense capture
// (Will, De Martino & Bezerra, STAG 2018; the exact pipeline is docs/method.md).
//
// Recipe:
//   1. Load a capture (positions [T, 3*M] in mm, NaN = missing):
//        optimark::Capture capture = optimark::io::read_csv("take.csv").capture;
//      or use the built-in dense capture: optimark::synthesize_face() (<optimark/synth.hpp>).
//   2. Say which markers form which region (or one region of all):
//        optimark::RegionMap regions = optimark::RegionMap::single(capture);
//   3. Set parameters (defaults: stride 5, refinement 1.0, PearsonSum):
//        optimark::LayoutParameters params; params.refinement = 1.1;
//   4. Compute:
//        optimark::LayoutResult result = optimark::compute_layout(capture, regions, params);
//   5. Read the results: result.layout (one marker per cluster, position at the rest frame),
//      result.regions[r].clustering (clusters, members), mean_correlation, threshold.
//
// The library, by stage. The core pipeline sits at the top, one header per method step, in
// order; each folder below it is one stage with an umbrella header of the same name. A header
// includes only headers of its own or an earlier stage (tests/hygiene checks it):
//   support/ (support.hpp)   machinery, not method steps: memory.hpp (large allocations refused
//                            past the memory available), parallel.hpp (parallel_for: independent
//                            work on several threads, same results), allocator.hpp
//                            (tune_allocator: big temporaries reused, not mapped anew)
//   core   types.hpp         Capture, Region, RegionMap, Matrix<Scalar>
//          regions.hpp       region map -> marker indices (checks), regions by name prefix
//          sample.hpp        steps 1-2: stride, listwise deletion, position matrices
//          covariance.hpp    step 3's kernels: naive reference, rank-update
//          correlation.hpp   steps 3-5: per-axis Pearson, metric policies, mean correlation
//          displacement.hpp  step 7: largest displacement from the rest frame
//          cluster.hpp       steps 8-9: GreedyMaxDisplacement, Reallocation, Compose
//   fast/  (fast.hpp)        SIMD kernel, matrix-free clustering, streaming statistics
//   clean/ (clean.hpp)       gap filling, pairwise-complete correlation, head stabilisation
//   core   layout.hpp        steps 6 and 10: the pipeline per region, target-count search
//   rig/   (rig.hpp)         mirror, mesh, influence weights, driving a mesh
//   eval/  (eval.hpp)        how a layout is judged: the protocol, held-out errors, nested
//   select/ (select.hpp)     how markers are chosen: the method seam, baselines, greedy, the optimiser
//   compare/ (compare.hpp)   methods side by side at several K, the recommendation
//   io/    (io.hpp)          C3D, TRC, Maya ASCII, CSV, OBJ; JSON and glTF need their packages
//   svg/   (svg.hpp)         the pictures
//   html/  (html.hpp)        the 3D viewer: one self-contained page (three.js) per layout, evaluation, influence
//   synth/ (synth.hpp)       the built-in capture and large synthetic inputs
// This header includes the library without io/, svg/, html/ and synth/ (include those by name).
#pragma once

#include "version.hpp"
#include "errors.hpp"
#include "support/memory.hpp"
#include "types.hpp"
#include "support/parallel.hpp"
#include "support/allocator.hpp"
#include "regions.hpp"
#include "sample.hpp"
#include "covariance.hpp"
#include "correlation.hpp"
#include "displacement.hpp"
#include "cluster.hpp"
#include "fast.hpp"
#include "clean.hpp"
#include "layout.hpp"
#include "rig.hpp"
#include "eval.hpp"
#include "select.hpp"
#include "compare.hpp"
