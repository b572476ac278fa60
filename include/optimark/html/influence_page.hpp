// The influence page: choose a layout marker from the list (or click it), see its weights
// (rig/influence.hpp) as a heat map on the mesh, or on the dense markers when there is none.
// Everything is at rest: the weights do not move.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../rig/influence.hpp"
#include "../rig/mesh.hpp"
#include "../types.hpp"
#include "page.hpp"

namespace optimark {
namespace html {

struct InfluencePageOptions : PageOptions {
  std::vector<std::string> vertex_names;  // the dense markers' names when the vertices are markers
};

/// The page of `w` over `vertices` ([V, 3], mm) with `faces` (empty: the vertices are drawn as
/// points, e.g. the dense markers), the layout markers at `layout_positions` ([K, 3], mm, in
/// w.markers order).
inline Page influence_page(const InfluenceWeights& w, const Eigen::MatrixXd& vertices, const std::vector<MeshFace>& faces,
                           const Eigen::MatrixXd& layout_positions, const InfluencePageOptions& options = {}) {
  const Index v = vertices.rows(), k = Index(w.markers.size());
  if (w.vertices() != v || vertices.cols() != 3 || layout_positions.rows() != k || layout_positions.cols() != 3 || k == 0)
    throw invalid_input("html.influence_sizes", "influence page: " + std::to_string(w.vertices()) + " weight rows, " +
                                                    std::to_string(v) + " vertices, " + std::to_string(k) +
                                                    " layout markers, " + std::to_string(layout_positions.rows()) +
                                                    " layout positions");
  Page page;
  page.kind = "influence";
  page.title = options.title.empty() ? "optimark influence" : options.title;
  page.data["kind"] = "influence";
  page.data["credit"] = options.credit;
  std::vector<std::string> names = options.vertex_names;
  if (Index(names.size()) != v) {
    names.clear();
    for (Index i = 0; i < v; ++i) names.push_back("vertex " + std::to_string(i));
  }
  page.data["markers"] = {{"names", names},
                          {"region", std::vector<Index>(std::size_t(v), -1)},
                          {"cluster", std::vector<Index>(std::size_t(v), -1)},
                          {"representative", json::array()},
                          {"palette", {"#9aa0a6"}},
                          {"largest_displacement_mm", nullptr}};
  page.data["regions"] = json::array();
  const Eigen::Vector3d centre = v > 0 ? Eigen::Vector3d(0.5 * (vertices.colwise().minCoeff() + vertices.colwise().maxCoeff()))
                                       : Eigen::Vector3d::Zero();
  std::vector<float> xyz(std::size_t(3 * v));
  for (Index i = 0; i < v; ++i)
    for (int a = 0; a < 3; ++a) xyz[std::size_t(3 * i + a)] = float(vertices(i, a) - centre(a));
  page.data["vertices"] = {{"count", v}, {"centre", {centre(0), centre(1), centre(2)}}};
  page.blocks.emplace_back("optimark-vertices", little_endian_base64(xyz));
  json positions = json::array(), dummy = json::array();
  for (Index j = 0; j < k; ++j) {
    positions.push_back({layout_positions(j, 0), layout_positions(j, 1), layout_positions(j, 2)});
    dummy.push_back(j);
  }
  page.data["layout"] = {{"markers", dummy}, {"positions", positions}, {"names", w.markers}, {"twins", json::array()}};
  page.data["view"] = view_json(choose_view(vertices, Eigen::VectorXd(), options.up));  // no motion here
  if (!faces.empty()) {
    Mesh mesh;
    mesh.vertices = vertices;
    mesh.faces = faces;
    add_mesh(page, mesh);
    page.data["hide_dense"] = true;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "%lld %s over %lld layout markers", static_cast<long long>(v),
                faces.empty() ? "dense markers" : "mesh vertices", static_cast<long long>(k));
  page.data["summary"] = {buf, "kernel " + w.kernel + ", radius " + std::to_string(w.radius_mm).substr(0, 6) + " mm" +
                                   (w.max_influences > 0 ? ", at most " + std::to_string(w.max_influences) + " per vertex" : "")};
  // Each layout marker's weights over every vertex, from the sparse rows in one pass.
  std::vector<std::vector<float>> columns(std::size_t(k), std::vector<float>(static_cast<std::size_t>(v), 0.0f));
  for (Index i = 0; i < v; ++i)
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(w.weights, i); it; ++it)
      columns[std::size_t(it.col())][std::size_t(i)] = float(it.value());
  for (Index j = 0; j < k; ++j)
    page.blocks.emplace_back("optimark-weights-" + std::to_string(j), little_endian_base64(columns[std::size_t(j)]));
  page.data["influence"] = {{"names", w.markers}, {"vertex_count", v}};
  return page;
}

}  // namespace html
}  // namespace optimark
