// optimark influence: per-vertex weights over the layout markers (the paper's region of main
// influence; include/optimark/rig/influence.hpp) for a mesh, or for the dense markers themselves;
// weights as CSV or JSON, and the influence picture (SVG).
#include <optimark/rig/influence.hpp>
#include <optimark/svg/influence_svg.hpp>
#include <optimark/html/influence_page.hpp>
#include <optimark/io/weights.hpp>
#include <optimark/io/json.hpp>
#include <optimark/io/mesh_file.hpp>

#include "cli.hpp"
#include "layout_input.hpp"
#include "viewer_assets.hpp"

namespace optimark_cli {
namespace {

struct InfluenceArgs {
  Preprocess pre;
  std::string layout, mesh, out, json_out, svg_out, html_out, credit, kernel = "wendland-c2", mesh_units = "auto", up = "auto";
  double radius = 0;
  optimark::Index max_influences = 0;
  bool quiet = false;
};

int run(const InfluenceArgs& a) {
  const Log log{a.quiet};
  for (const auto& o : {a.out, a.json_out, a.svg_out, a.html_out})
    refuse_overwrite(o, {a.pre.input, a.pre.regions, a.layout, a.mesh});
  const optimark::html::ViewerAssets assets =
      a.html_out.empty() ? optimark::html::ViewerAssets{} : optimark::html::embedded_viewer_assets();
  Preprocess pre = a.pre;
  Input in = pre.load(log);
  if (!a.credit.empty()) in.credit += "; " + a.credit;
  const LayoutInput layout = read_layout_for(a.layout, in.capture);
  optimark::Mesh mesh;
  if (!a.mesh.empty()) {
    mesh = read_mesh(a.mesh, a.mesh_units);
    log("mesh %s: %lld vertices, %zu faces", a.mesh.c_str(), static_cast<long long>(mesh.vertex_count()),
        mesh.faces.size());
  }
  std::vector<std::string> vertex_names;
  if (a.mesh.empty()) {
    std::vector<optimark::Index> rows;
    for (optimark::Index i = 0; i < layout.sources.size(); ++i)
      if (!layout.sources.reflected[std::size_t(i)]) rows.push_back(i);
    mesh.vertices.resize(optimark::Index(rows.size()), 3);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      mesh.vertices.row(optimark::Index(i)) = layout.sources.positions.row(rows[i]);
      vertex_names.push_back(layout.sources.names[std::size_t(rows[i])]);
    }
    log("no --mesh: weights for the %zu dense markers themselves (their rest positions)", rows.size());
  }
  optimark::InfluenceParameters p;
  p.radius_mm = a.radius;
  p.max_influences = a.max_influences;
  const optimark::InfluenceWeights w =
      a.kernel == "gaussian" ? optimark::compute_influence<optimark::Gaussian>(layout.sources, mesh.vertices, p)
                             : optimark::compute_influence<optimark::WendlandC2>(layout.sources, mesh.vertices, p);
  double per_vertex = w.vertices() > 0 ? double(w.weights.nonZeros()) / double(w.vertices()) : 0;
  std::printf("influence: %lld vertices over %zu layout markers (kernel %s, radius %.3f mm%s), %.2f influences per "
              "vertex, %lld vertex(es) beyond the radius of every dense marker (nearest cluster)\n",
              static_cast<long long>(w.vertices()), w.markers.size(), w.kernel.c_str(), w.radius_mm,
              a.radius > 0 ? "" : ", default: 2 x median nearest-neighbour distance", per_vertex,
              static_cast<long long>(w.fallback));
  optimark::io::write_weights(a.out, w);
  log("wrote %s", a.out.c_str());
  if (!a.json_out.empty()) write_output(log, a.json_out, optimark::io::format_weights_json(w));
  if (!a.svg_out.empty()) {
    optimark::InfluenceSvgOptions o;
    o.credit = in.credit;
    write_output(log, a.svg_out, optimark::influence_svg(mesh.vertices, mesh.faces, w, layout.positions, o));
  }
  if (!a.html_out.empty()) {
    optimark::html::InfluencePageOptions o;
    o.credit = in.credit;
    o.vertex_names = vertex_names;
    o.up = a.up;
    const optimark::html::Page page = optimark::html::influence_page(w, mesh.vertices, mesh.faces, layout.positions, o);
    log("viewer: %s", optimark::html::view_text(page.data["view"]).c_str());
    write_output(log, a.html_out, page.text(assets));
  }
  return 0;
}

}  // namespace

Command add_influence_command(CLI::App& app) {
  auto args = std::make_shared<InfluenceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "influence", "influence weights of the layout markers for a mesh (the paper's region of main influence)");
  args->pre.add_options(cmd);
  cmd->add_option("--layout", args->layout, "layout report from `optimark layout --json` (of the same capture)")
      ->required();
  cmd->add_option("--mesh", args->mesh,
                  "mesh (.obj, .gltf, .glb) in the capture's frame (see --mesh-units); default: the dense markers");
  add_mesh_units_option(cmd, args->mesh_units);
  cmd->add_option("--out", args->out, "weights: .csv (vertex,marker,weight) or .json")->required();
  cmd->add_option("--json", args->json_out, "also write the weights as JSON here");
  cmd->add_option("--svg", args->svg_out, "write the influence picture (SVG) here");
  cmd->add_option("--html", args->html_out, "write the 3D viewer of the weights here (one self-contained HTML file)");
  add_up_option(cmd, args->up);
  cmd->add_option("--credit", args->credit, "data credit line for the pictures (e.g. the data's licence)");
  cmd->add_option("--radius", args->radius,
                  "fall-off radius in mm (default 0: 2 x the median nearest-neighbour distance of the dense markers)");
  cmd->add_option("--kernel", args->kernel, "fall-off: wendland-c2 (default) or gaussian")
      ->check(CLI::IsMember({"wendland-c2", "gaussian"}));
  cmd->add_option("--max-influences", args->max_influences,
                  "keep the k largest weights per vertex, renormalised (e.g. 4 or 8; default 0: all)");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress messages on stderr");
  return {cmd, [args] { return run(*args); }};
}

}  // namespace optimark_cli
