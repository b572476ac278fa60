// Files in and out. Captures: C3D, TRC, Maya ASCII, wide CSV (io/capture_file.hpp dispatches
// by extension); meshes: OBJ. Not included here because they need a package of their own:
// io/json.hpp and io/weights.hpp (nlohmann/json), io/gltf.hpp and io/mesh_file.hpp (tinygltf).
#pragma once

#include "io/c3d.hpp"
#include "io/capture_file.hpp"
#include "io/csv.hpp"
#include "io/files.hpp"
#include "io/maya_ascii.hpp"
#include "io/obj.hpp"
#include "io/trc.hpp"
