// A deformed mesh over time: what drive() produces and the glTF / OBJ-sequence writers take.
// Kept apart from drive.hpp so that a writer needs no part of the layout pipeline.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "../types.hpp"

namespace optimark {

/// A deformed sequence: the frames exported and the vertex positions at each.
struct DrivenSequence {
  std::vector<Index> frames;              // capture frames, ascending
  double frame_rate = 60;                 // Hz (time of frame f = f / frame_rate)
  std::vector<Eigen::MatrixXd> positions; // one [V, 3] per frame, mm
};

}  // namespace optimark
