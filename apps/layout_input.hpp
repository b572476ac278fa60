// Shared by influence and drive: a layout report read back and matched to its capture.
#pragma once

#include <string>
#include <vector>

#include <optimark/rig/influence.hpp>
#include <optimark/io/weights.hpp>
#include <optimark/io/json.hpp>

namespace optimark_cli {

struct LayoutInput {
  optimark::io::LayoutReport report;
  std::vector<optimark::LayoutCluster> clusters;
  optimark::InfluenceSources sources;
  Eigen::MatrixXd positions;  // [K, 3]: the layout markers (twins included), mm
};

/// Reads `path` and checks it belongs to `capture` ("influence.foreign_layout": "layout JSON
/// from a different capture").
inline LayoutInput read_layout_for(const std::string& path, const optimark::Capture& capture) {
  LayoutInput in;
  in.report = optimark::io::read_layout_json(path);
  if (in.report.frames >= 0 && in.report.frames != capture.frames())
    throw optimark::invalid_input("influence.foreign_layout",
                                  "layout JSON from a different capture: '" + path + "' was computed on " +
                                      std::to_string(in.report.frames) + " frames ('" + in.report.source +
                                      "'), the capture has " + std::to_string(capture.frames()) + " ('" +
                                      capture.source + "')");
  in.clusters = optimark::io::layout_clusters(in.report, path);
  in.sources = optimark::influence_sources(capture, in.clusters, in.report.has_plane ? &in.report.plane : nullptr);
  in.positions.resize(optimark::Index(in.report.layout.size()), 3);
  for (std::size_t k = 0; k < in.report.layout.size(); ++k)
    in.positions.row(optimark::Index(k)) = in.report.layout[k].position.transpose();
  return in;
}

}  // namespace optimark_cli
