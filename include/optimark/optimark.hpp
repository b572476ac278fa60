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
// The stages, one header each, in pipeline order (read, stabilise, sample, correlate,
// cluster, lay out, mirror, influence, evaluate):
//   types.hpp            Capture, Region, RegionMap
//   io/*.hpp             C3D, TRC, Maya ASCII, wide CSV, OBJ, glTF, JSON (not included here:
//                        io/json.hpp needs nlohmann/json, io/gltf.hpp tinygltf)
//   gaps.hpp             gap filling, pairwise-complete correlation
//   stabilize.hpp        rigid head stabilisation (Kabsch), automatic stable set
//   regions.hpp          region map -> marker indices (checks), regions by name prefix
//   sample.hpp           steps 1-2: stride, listwise deletion, position matrices
//   covariance.hpp       covariance kernels (naive reference, rank-update)
//   simd_covariance.hpp  the fused AVX-512/AVX2 kernel with run-time dispatch
//   correlation.hpp      steps 3-5: per-axis Pearson, metric policies, mean correlation
//   streaming.hpp        mergeable correlation accumulators (chunked, distributed)
//   displacement.hpp     step 7: largest displacement from the rest frame
//   cluster.hpp          steps 8-9: GreedyMaxDisplacement, Reallocation, Compose
//   matrix_free.hpp      the same clustering without the M x M matrix (dense inputs)
//   layout.hpp           the pipeline per region, target-count search
//   mirror.hpp           symmetry plane, mirrored twins
//   mesh.hpp             triangle meshes
//   influence.hpp        region of main influence: per-vertex weights (fall-off policies)
//   drive.hpp            driving a mesh by the layout markers
//   evaluate.hpp         held-out reconstruction protocol and error statistics
//   baselines.hpp        random, farthest-point, k-medoids, QR-pivoting marker choices
//   select.hpp           greedy forward selection on the held-out error
//   synth.hpp            the built-in dense capture; synth_dense.hpp large synthetic inputs
//   svg.hpp, influence_svg.hpp, eval_svg.hpp   pictures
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
#include "gaps.hpp"
#include "stabilize.hpp"
#include "simd_covariance.hpp"
#include "streaming.hpp"
#include "matrix_free.hpp"
#include "mirror.hpp"
#include "mesh.hpp"
#include "influence.hpp"
#include "drive.hpp"
#include "evaluate.hpp"
#include "baselines.hpp"
#include "select.hpp"
