// optimark: optimized facial motion-capture marker layouts from a dense capture
// (Will, De Martino & Bezerra, STAG 2018; the exact pipeline is docs/method.md).
//
// Recipe:
//   1. Load a capture (positions [T, 3*M] in mm, NaN = missing):
//        optimark::Capture capture = optimark::io::read_csv("take.csv").capture;
//      or use the built-in dense capture: optimark::synthesize_face().
//   2. Say which markers form which region (or one region of all):
//        optimark::RegionMap regions = optimark::RegionMap::single(capture);
//   3. Set parameters (defaults: stride 5, refinement 1.0, PearsonSum):
//        optimark::LayoutParameters params; params.refinement = 1.1;
//   4. Compute:
//        optimark::LayoutResult result = optimark::compute_layout(capture, regions, params);
//   5. Read the results: result.layout (one marker per cluster, position at the rest frame),
//      result.regions[r].clustering (clusters, members), mean_correlation, threshold.
//
// The stages, one header each, in pipeline order:
//   types.hpp        Capture, Region, RegionMap
//   regions.hpp      region map -> marker indices (checks)
//   sample.hpp       steps 1-2: stride, listwise deletion, position matrices
//   covariance.hpp   covariance kernels (naive reference, rank-update)
//   correlation.hpp  steps 3-5: per-axis Pearson, metric policies, mean correlation
//   displacement.hpp step 7: largest displacement from the rest frame
//   cluster.hpp      steps 8-9: GreedyMaxDisplacement, Reallocation, Compose
//   layout.hpp       the pipeline per region, target-count search
//   synth.hpp        the built-in dense capture
//   io/csv.hpp       wide CSV in and out
//   svg.hpp          the layout picture
// io/json.hpp (regions and layout JSON) needs nlohmann/json and is not included here.
#pragma once

#include "version.hpp"
#include "errors.hpp"
#include "types.hpp"
#include "regions.hpp"
#include "sample.hpp"
#include "covariance.hpp"
#include "correlation.hpp"
#include "displacement.hpp"
#include "cluster.hpp"
#include "layout.hpp"
