// optimark rig: fit a driving model (include/optimark/rig/fit_rig.hpp) from a layout's markers
// to every dense marker, or a mesh, on a dense capture, and write it as one glTF file: the rest
// mesh with one morph target per layout-marker axis (include/optimark/io/rig_gltf.hpp). Fit
// once, then drive it with every capture of those markers: `optimark drive --rig`.
#include <optimark/rig/fit_rig.hpp>
#include <optimark/io/rig_gltf.hpp>
#include <optimark/io/mesh_file.hpp>

#include <cstdio>

#include "cli.hpp"
#include "layout_input.hpp"

namespace optimark_cli {
namespace {

struct RigArgs {
  Preprocess pre;
  std::string layout, mesh, out, json_out, model = "sparse", mesh_units = "auto";
  std::string weight_unit = "mm";
  optimark::Index max_markers = 8, stride = 1, folds = 5;
  int threads = 0;
  bool quiet = false;
};

int run(const RigArgs& a) {
  const Log log{a.quiet};
  const std::string ext = optimark::io::extension_of(a.out);
  if (ext != "glb" && ext != "gltf")
    throw optimark::invalid_input("cli.rig_out", "--out must end in .glb (binary glTF) or .gltf, got '" + a.out + "'");
  for (const auto& o : {a.out, a.json_out}) refuse_overwrite(o, {a.pre.input, a.pre.regions, a.layout, a.mesh});
  refuse_overwrite(a.json_out, {a.out});
  optimark::RigFitParameters p;
  p.model = a.model;
  p.max_markers = a.max_markers;
  p.stride = a.stride;
  p.folds = a.folds;
  p.threads = checked_threads(a.threads);
  Preprocess pre = a.pre;
  Input in = pre.load(log);
  const LayoutInput layout = read_layout_for(a.layout, in.capture);
  optimark::Mesh mesh;
  if (!a.mesh.empty()) {
    mesh = read_mesh(a.mesh, a.mesh_units);
    log("mesh %s: %lld vertices, %zu faces", a.mesh.c_str(), static_cast<long long>(mesh.vertex_count()),
        mesh.faces.size());
  }
  optimark::DrivingModel rig =
      optimark::fit_driving_model(in.capture, layout.clusters, layout.report.has_plane ? &layout.report.plane : nullptr,
                                  a.mesh.empty() ? nullptr : &mesh, p);
  rig.weight_unit_mm = a.weight_unit == "cm" ? 10.0 : 1.0;
  const std::string bytes = optimark::io::format_rig_gltf(rig, a.mesh.empty() ? std::vector<optimark::MeshFace>{} : mesh.faces,
                                                          ext == "glb");
  write_output(log, a.out, bytes);
  if (!a.json_out.empty()) write_output(log, a.json_out, optimark::io::rig_info(rig).dump(2) + "\n");
  char ridge[64] = "";
  if (rig.model != "influence") std::snprintf(ridge, sizeof ridge, ", ridge %g", rig.ridge);
  std::printf("rig: %s model, %lld layout markers -> %lld vertices (%s)%s, fitted on %zu frames; held-out RMSE %.3f mm, "
              "edge RMSE %.3f mm; wrote %s (%.1f MB, %lld morph targets)\n",
              rig.model.c_str(), static_cast<long long>(rig.marker_count()), static_cast<long long>(rig.vertices()),
              rig.fit.vertices.c_str(), ridge, rig.fit.frames.size(), rig.fit.rmse_mm, rig.fit.edge_rmse_mm, a.out.c_str(),
              double(bytes.size()) / 1e6, static_cast<long long>(3 * rig.marker_count()));
  return 0;
}

}  // namespace

Command add_rig_command(CLI::App& app) {
  auto args = std::make_shared<RigArgs>();
  CLI::App* cmd = app.add_subcommand(
      "rig", "fit a driving rig from the layout markers to the face on a dense capture; one glTF with a shape key per "
             "marker axis");
  args->pre.add_options(cmd);
  cmd->add_option("--layout", args->layout, "layout report from `optimark layout --json` (of the same capture)")
      ->required();
  cmd->add_option("--model", args->model,
                  "influence (the paper's weights), linear (the ridge map of evaluate, dense) or sparse (default: each "
                  "vertex on at most --max-markers markers)")
      ->check(CLI::IsMember({"influence", "linear", "sparse"}));
  cmd->add_option("--max-markers", args->max_markers, "sparse: at most this many layout markers per vertex (default 8)");
  cmd->add_option("--mesh", args->mesh,
                  "the face to drive (.obj, .gltf, .glb) in the capture's frame (see --mesh-units); default: the dense "
                  "markers. A mesh of the dense markers' count within 0.5 mm of them at rest is theirs; any other gets "
                  "their motion interpolated");
  add_mesh_units_option(cmd, args->mesh_units);
  cmd->add_option("--out", args->out, "the rig: .glb (binary glTF) or .gltf, positions in metres")->required();
  cmd->add_option("--weight-unit", args->weight_unit,
                  "the shape keys' unit: mm (default; a weight of 1 = 1 mm of marker displacement) or cm (for faces "
                  "whose markers move more than 10 mm: Blender clamps shape keys to -10..10)")
      ->check(CLI::IsMember({"mm", "cm"}));
  cmd->add_option("--json", args->json_out, "also write the rig's description (its extras.optimark) as JSON here");
  cmd->add_option("--stride", args->stride, "fit on every N-th frame (default 1: all)");
  cmd->add_option("--folds", args->folds,
                  "contiguous blocks of the ridge's cross-validation and the held-out error (default 5)");
  add_threads_option(cmd, args->threads);
  cmd->add_flag("--quiet,-q", args->quiet, "no progress messages on stderr");
  return {cmd, [args] { return run(*args); }};
}

}  // namespace optimark_cli
