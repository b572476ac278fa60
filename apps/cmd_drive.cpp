// optimark drive: deform a mesh by the layout markers' motion over a capture,
// v(t) = v_rest + sum_k w_k(v) (p_k(t) - p_k(t_0)) (include/optimark/drive.hpp); out as glTF
// (one morph target per exported frame plus an animation of the weights) or an OBJ sequence.
//
// This translation unit holds tinygltf's implementation for the whole tool.
#define OPTIMARK_TINYGLTF_IMPLEMENTATION
#include <optimark/io/gltf.hpp>

#include <optimark/rig/drive.hpp>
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
  std::string layout, weights, mesh, out, mesh_units = "auto";
  optimark::Index stride = 1, max_frames = 0;
  bool quiet = false;
};

int run(const DriveArgs& a) {
  const Log log{a.quiet};
  const std::string ext = optimark::io::extension_of(a.out);
  if (ext != "gltf" && ext != "glb" && ext != "obj")
    throw optimark::invalid_input("cli.drive_out", "--out must end in .gltf, .glb or .obj (an OBJ sequence), got '" +
                                                       a.out + "'");
  refuse_overwrite(a.out, {a.pre.input, a.pre.regions, a.layout, a.mesh, a.weights});
  Preprocess pre = a.pre;
  Input in = pre.load(log);
  const LayoutInput layout = read_layout_for(a.layout, in.capture);
  const optimark::Mesh mesh = optimark::io::read_mesh(a.mesh, mesh_mm_per_unit(a.mesh_units));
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
  cmd->add_option("--layout", args->layout, "layout report from `optimark layout --json`")->required();
  cmd->add_option("--weights", args->weights, "weights from `optimark influence` (.csv or .json)")->required();
  cmd->add_option("--mesh", args->mesh, "the mesh the weights are for (.obj, .gltf, .glb)")->required();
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
