// Files in and out. Captures: C3D, TRC, Maya ASCII, wide CSV (io/capture_file.hpp dispatches
// by extension); meshes: OBJ. Not included here because they need a package of their own:
// io/json.hpp and io/weights.hpp (nlohmann/json), io/gltf.hpp and io/mesh_file.hpp (tinygltf),
// io/rig_gltf.hpp (a driving rig as glTF: tinygltf and nlohmann/json).
//
// One set of verbs for every format X (c3d, trc, csv, obj, regions_json, layout_json, weights,
// rig_gltf, and the by-extension capture; the read-only inputs maya_ascii, gltf and the
// by-extension mesh have read_X and parse_X, and glTF is written as an animation,
// format_gltf_animation and write_gltf_animation):
//   read_X(path, ...)          the file at `path`                      -> a value
//   parse_X(bytes, name, ...)  the same from memory; `name` in messages -> the same value
//   format_X(value, ...)       the bytes (std::string) a writer writes
//   write_X(path, value, ...)  format_X written atomically (a temporary file, then a rename)
//   X_to_json(value)           JSON formats only: a JSON value (nlohmann::ordered_json), to
//                              embed; format_X_json is its text
// Warnings: every capture reader (read_c3d, read_trc, read_csv, read_maya_ascii,
// read_capture and their parse_X) returns CaptureReadResult (io/capture_read_result.hpp): the
// capture and what was read around; TRC and Maya ASCII give none. A format's full record has
// its own reader, named after it: read_c3d_file -> C3DFile (header facts, parameter tree,
// warnings), read_maya_ascii_take -> MayaAsciiTake (time mapping), read_gltf_mesh -> GltfMesh
// (morph targets, key times). The other readers (meshes, regions, layout reports, weights)
// return their value and have no warnings: what they cannot read exactly is a parse_error.
// Errors: parse_error (the file and the line or byte), io_error (the OS refused), invalid_input
// (an unknown extension, a value a writer cannot store).
//
//   optimark::io::CaptureReadResult in = optimark::io::read_capture("take.c3d");
//   for (const std::string& w : in.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
//   optimark::io::write_capture("take.trc", in.capture);
#pragma once

#include "io/c3d.hpp"
#include "io/capture_file.hpp"
#include "io/capture_read_result.hpp"
#include "io/csv.hpp"
#include "io/files.hpp"
#include "io/maya_ascii.hpp"
#include "io/obj.hpp"
#include "io/trc.hpp"
