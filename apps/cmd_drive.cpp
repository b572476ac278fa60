// optimark drive: deform a mesh by the layout markers' motion over a capture,
// v(t) = v_rest + sum_k w_k(v) (p_k(t) - p_k(t_0)) (include/optimark/rig/drive.hpp); out as glTF
// (one morph target per exported frame plus an animation of the weights) or an OBJ sequence.
// With --rig (a rig from `optimark rig`, include/optimark/io/rig_gltf.hpp) it drives that rig
// by a capture of its markers instead: out the rig plus an animation of its morph weights (the
// markers' displacements in mm), or with --bake one morph target per frame as above.
#include <optimark/io/gltf.hpp>
#include <optimark/rig/drive.hpp>
#include <optimark/rig/driving_model.hpp>
#include <optimark/io/rig_gltf.hpp>
#include <optimark/io/weights.hpp>
#include <optimark/io/mesh_file.hpp>
#include <optimark/io/obj.hpp>

#include <cstdio>

#include "cli.hpp"
#include "layout_input.hpp"

namespace optimark_cli {
namespace {

struct DriveArgs {
  Preprocess pre;
  std::string layout, weights, mesh, out, rig, mesh_units = "auto";
  optimark::Index stride = 1, max_frames = 0, rest_frame = -1;
  bool quiet = false, bake = false;
};

/// drive --rig: the rig read back, driven by a capture of its markers.
int run_rig(const DriveArgs& a) {
  const Log log{a.quiet};
  if (!a.layout.empty() || !a.weights.empty())
    throw optimark::invalid_input("cli.drive_args", "--rig drives a fitted rig: --layout and --weights go without it");
  const std::string ext = optimark::io::extension_of(a.out);
  if (ext != "gltf" && ext != "glb" && ext != "obj")
    throw optimark::invalid_input("cli.drive_out", "--out must end in .gltf, .glb or .obj (an OBJ sequence), got '" +
                                                       a.out + "'");
  const std::vector<std::string> inputs = {a.pre.input, a.pre.regions, a.rig, a.mesh};
  refuse_overwrite(a.out, inputs);
  const optimark::io::RigFile rig = optimark::io::read_rig_gltf(a.rig);
  optimark::Mesh mesh = rig.mesh;  // the rig's base mesh (rest + c, mm) and triangles
  if (!a.mesh.empty()) {
    // A render mesh of the rig's vertices: its polygons, texture coordinates and normals, the
    // rig's positions.
    optimark::Mesh given = read_mesh(a.mesh, a.mesh_units);
    if (given.vertex_count() != rig.model.vertices())
      throw optimark::invalid_input("drive.rig_size", "mesh '" + a.mesh + "' has " + std::to_string(given.vertex_count()) +
                                                          " vertices, rig '" + a.rig + "' " +
                                                          std::to_string(rig.model.vertices()));
    given.vertices = rig.mesh.vertices;
    mesh = std::move(given);
  }
  Preprocess pre = a.pre;
  Input in = pre.load(log);
  const optimark::Index rest = a.rest_frame < 0 ? 0 : a.rest_frame;
  const optimark::LayoutTracks tracks = optimark::performance_tracks(in.capture, rig.model.markers, rest);
  const auto frames = optimark::every_nth_frame(in.capture.frames(), a.stride, a.max_frames);
  log("%s rig %s: %lld vertices, %zu markers; capture %s: %lld frames, rest frame %lld", rig.model.model.c_str(),
      a.rig.c_str(), static_cast<long long>(rig.model.vertices()), rig.model.markers.size(), in.capture.source.c_str(),
      static_cast<long long>(in.capture.frames()), static_cast<long long>(rest));
  if (ext == "obj" || a.bake) {
    const optimark::DrivenSequence seq = optimark::drive(rig.model, tracks, frames);
    if (ext == "obj") {
      const std::string stem = a.out.substr(0, a.out.size() - 4);
      std::vector<std::string> paths;
      for (std::size_t i = 0; i < seq.frames.size(); ++i) {
        char num[32];
        std::snprintf(num, sizeof num, "_%06lld.obj", static_cast<long long>(seq.frames[i]));
        paths.push_back(stem + num);
      }
      for (const auto& path : paths) refuse_overwrite(path, inputs);
      const double unit = a.mesh_units == "auto" ? 1.0 : mesh_mm_per_unit(a.mesh_units);
      for (std::size_t i = 0; i < seq.frames.size(); ++i) {
        const Eigen::MatrixXd frame = seq.positions[i] / unit;
        optimark::io::write_obj(paths[i], mesh, &frame,
                                {"optimark drive: frame " + std::to_string(seq.frames[i]) + " of " + in.capture.source +
                                 " by rig " + a.rig + " (" + (a.mesh_units == "auto" ? std::string("mm") : a.mesh_units) +
                                 ")"});
      }
      std::printf("drive: wrote %zu OBJ frames %s_NNNNNN.obj\n", seq.frames.size(), stem.c_str());
    } else {
      optimark::io::write_gltf_animation(a.out, mesh, seq);  // metres, as glTF specifies
      std::printf("drive: wrote %s (%zu morph targets, %.3f s)\n", a.out.c_str(), seq.frames.size(),
                  double(seq.frames.back() - seq.frames.front()) / seq.frame_rate);
    }
    return 0;
  }
  // The rig plus its animation: the morph weights are the markers' displacements (mm).
  optimark::io::RigAnimation take;
  take.weights.resize(optimark::Index(frames.size()), tracks.displacement.cols());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    take.times.push_back(double(frames[i]) / tracks.frame_rate);
    take.weights.row(optimark::Index(i)) = tracks.displacement.row(frames[i]);
  }
  // Blender clamps a shape key's value to -10..10 (its widest range): say so before an artist
  // finds the jaw stuck.
  const double largest = take.weights.size() ? take.weights.cwiseAbs().maxCoeff() / rig.model.weight_unit_mm : 0.0;
  if (largest > 10)
    std::fprintf(stderr,
                 "note: a morph weight reaches %.1f; Blender's shape keys stop at -10..10, so it would clamp there: "
                 "write the rig with `optimark rig --weight-unit cm`\n",
                 largest);
  nlohmann::ordered_json info = rig.info;
  info["take"] = {{"source", in.capture.source},
                  {"capture_frames", in.capture.frames()},
                  {"frames", optimark::Index(frames.size())},
                  {"stride", a.stride},
                  {"rest_frame", rest},
                  {"frame_rate", tracks.frame_rate}};
  optimark::io::write_rig_gltf(a.out, rig.model, mesh.faces, &take, &info);
  std::printf("drive: wrote %s (the rig, %lld morph targets, and %zu frames of their weights, %.3f s)\n", a.out.c_str(),
              static_cast<long long>(3 * rig.model.marker_count()), frames.size(),
              double(frames.back() - frames.front()) / tracks.frame_rate);
  return 0;
}

int run(const DriveArgs& a) {
  if (!a.rig.empty()) return run_rig(a);
  if (a.layout.empty() || a.weights.empty() || a.mesh.empty())
    throw optimark::invalid_input("cli.drive_args", "drive needs --layout, --weights and --mesh (the influence weights "
                                                    "of `optimark influence`), or --rig (a rig of `optimark rig`)");
  if (a.bake || a.rest_frame >= 0)
    throw optimark::invalid_input("cli.drive_args", "--bake and --rest-frame go with --rig (without it every layout "
                                                    "marker's rest is its region's first kept frame)");
  const Log log{a.quiet};
  const std::string ext = optimark::io::extension_of(a.out);
  if (ext != "gltf" && ext != "glb" && ext != "obj")
    throw optimark::invalid_input("cli.drive_out", "--out must end in .gltf, .glb or .obj (an OBJ sequence), got '" +
                                                       a.out + "'");
  refuse_overwrite(a.out, {a.pre.input, a.pre.regions, a.layout, a.mesh, a.weights});
  Preprocess pre = a.pre;
  Input in = pre.load(log);
  const LayoutInput layout = read_layout_for(a.layout, in.capture);
  const optimark::Mesh mesh = read_mesh(a.mesh, a.mesh_units);
  const optimark::InfluenceWeights w = optimark::io::read_weights(a.weights);
  if (w.vertices() != mesh.vertex_count())
    throw optimark::invalid_input("drive.size", "weights '" + a.weights + "' are for " + std::to_string(w.vertices()) +
                                                    " vertices, mesh '" + a.mesh + "' has " +
                                                    std::to_string(mesh.vertex_count()));
  const optimark::LayoutTracks tracks = optimark::layout_tracks(
      in.capture, layout.clusters, layout.report.has_plane ? &layout.report.plane : nullptr);
  const auto frames = optimark::every_nth_frame(in.capture.frames(), a.stride, a.max_frames);
  const optimark::DrivenSequence seq = optimark::drive(mesh.vertices, w, tracks, frames);
  log("drove %lld vertices by %zu layout markers over %zu frame(s) (stride %lld)",
      static_cast<long long>(mesh.vertex_count()), w.markers.size(), frames.size(), static_cast<long long>(a.stride));
  if (ext == "obj") {
    const std::string stem = a.out.substr(0, a.out.size() - 4);
    std::vector<std::string> paths;
    for (std::size_t i = 0; i < seq.frames.size(); ++i) {
      char num[32];
      std::snprintf(num, sizeof num, "_%06lld.obj", static_cast<long long>(seq.frames[i]));
      paths.push_back(stem + num);
    }
    // Every frame file is an output: none may name an input (checked before writing any).
    for (const auto& path : paths) refuse_overwrite(path, {a.pre.input, a.pre.regions, a.layout, a.mesh, a.weights});
    // OBJ frames in the unit the mesh was read in when --mesh-units names one, else mm.
    const double unit = a.mesh_units == "auto" ? 1.0 : mesh_mm_per_unit(a.mesh_units);
    for (std::size_t i = 0; i < seq.frames.size(); ++i) {
      const Eigen::MatrixXd frame = seq.positions[i] / unit;
      optimark::io::write_obj(paths[i], mesh, &frame,
                              {"optimark drive: frame " + std::to_string(seq.frames[i]) + " of " + in.capture.source +
                               " (" + (a.mesh_units == "auto" ? std::string("mm") : a.mesh_units) + ")"});
    }
    std::printf("drive: wrote %zu OBJ frames %s_NNNNNN.obj\n", seq.frames.size(), stem.c_str());
  } else {
    optimark::io::write_gltf_animation(a.out, mesh, seq);  // metres, as glTF specifies
    std::printf("drive: wrote %s (%zu morph targets, %.3f s)\n", a.out.c_str(), seq.frames.size(),
                double(seq.frames.back() - seq.frames.front()) / seq.frame_rate);
  }
  return 0;
}

}  // namespace

Command add_drive_command(CLI::App& app) {
  auto args = std::make_shared<DriveArgs>();
  CLI::App* cmd = app.add_subcommand("drive", "deform a mesh by the layout markers' motion over a capture");
  args->pre.add_options(cmd);
  cmd->add_option("--layout", args->layout, "layout report from `optimark layout --json` (without --rig)");
  cmd->add_option("--weights", args->weights, "weights from `optimark influence` (.csv or .json; without --rig)");
  cmd->add_option("--mesh", args->mesh,
                  "the mesh the weights are for (.obj, .gltf, .glb); with --rig, optional: a render mesh of the rig's "
                  "vertices (its polygons and texture coordinates)");
  cmd->add_option("--rig", args->rig,
                  "a rig from `optimark rig` (.glb, .gltf): drive it by the --input capture of its markers (matched by "
                  "name; others ignored)");
  cmd->add_option("--rest-frame", args->rest_frame,
                  "with --rig: the capture frame whose marker positions are the rest pose (default 0)");
  cmd->add_flag("--bake", args->bake,
                "with --rig: write one morph target per frame (as without --rig) instead of the rig and its weights");
  cmd->add_option("--out", args->out,
                  ".gltf / .glb (morph targets + animation, metres) or .obj (one file per frame, in --mesh-units, "
                  "mm for auto)")
      ->required();
  add_mesh_units_option(cmd, args->mesh_units);
  cmd->add_option("--stride", args->stride, "export every N-th frame (default 1)");
  cmd->add_option("--max-frames", args->max_frames, "export at most this many frames (default 0: all)");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress messages on stderr");
  return {cmd, [args] { return run(*args); }};
}

}  // namespace optimark_cli
