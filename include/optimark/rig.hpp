// From a layout to a character: mirroring to the other side of the face, meshes, the region of
// main influence as per-vertex weights, and driving a mesh by the layout markers.
//   rig/mirror.hpp     symmetry plane from the data, mirrored twins
//   rig/mesh.hpp       polygon meshes
//   rig/influence.hpp  per-vertex weights from each cluster (fall-off policies)
//   rig/sequence.hpp   a deformed mesh over time
//   rig/drive.hpp      v(t) = v_rest + sum_k w_k(v) (p_k(t) - p_k(t_0))
//   rig/driving_model.hpp  the driving seam: u(t) = c + d(t) W, W sparse [3K, 3V]
//   rig/edges.hpp      edge error: how a driven surface tears
//   rig/fit_sparse.hpp per-vertex forward selection of at most P markers
//   rig/fit_rig.hpp    a driving model fitted on a dense capture (influence, linear, sparse)
#pragma once

#include "rig/drive.hpp"
#include "rig/driving_model.hpp"
#include "rig/edges.hpp"
#include "rig/fit_rig.hpp"
#include "rig/fit_sparse.hpp"
#include "rig/influence.hpp"
#include "rig/mesh.hpp"
#include "rig/mirror.hpp"
#include "rig/neighbours.hpp"
#include "rig/sequence.hpp"
