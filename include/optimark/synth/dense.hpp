// A generator of dense captures (mesh-vertex-like trajectories, thousands to 100k markers)
// for the matrix-free path and its benchmarks: smooth latent motions mixed spatially, so that
// neighbouring markers move together and clusters exist.
//
//   optimark::Capture c = optimark::synthesize_dense(100000, 1000, 7);
//   // c.positions size = [1000, 300000], mm; column 3m + a = marker m, axis a; no NaN
//
// Model. Markers lie on a face-sized sheet (140 x 180 mm, curved 40 mm in depth) at seeded
// random sheet coordinates (u, v) in [0, 1]^2. 16 latent sources sit at random points of the
// sheet; each has a smooth 3D motion, a sum of three sinusoids per axis (0.05-1 Hz at 60 Hz,
// 1-6 mm) that is zero at frame 0 (the rest pose). Marker m moves by
// sum_l w_ml * motion_l(t), w_ml proportional to exp(-|x_m - c_l|^2 / (2 * 0.1^2)) in sheet units,
// normalised to sum 1 (every marker moves, led by its nearest sources), plus
// 0.02 mm of uniform noise per sample (so no two markers are exactly alike and no column is
// constant). Same (markers, frames, seed), same capture, on every platform.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>

#include "../errors.hpp"
#include "../select/random.hpp"
#include "../types.hpp"

namespace optimark {

namespace detail {
/// Uniform numbers from splitmix64 (select/random.hpp): small, seedable, platform-independent.
struct DenseRng {
  std::uint64_t state;
  std::uint64_t next() { return splitmix64(state); }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
};

/// An empty generated capture at 60 Hz: markers "v0", "v1", ..., and its source
/// "GENERATOR(markers, frames, seed)" (the generators' common frame).
inline Capture generated_capture(const char* generator, Index markers, Index frames, std::uint64_t seed) {
  Capture c;
  c.frame_rate = 60.0;
  c.source = std::string(generator) + "(" + std::to_string(markers) + ", " + std::to_string(frames) + ", " +
             std::to_string(seed) + ")";
  c.marker_names.reserve(std::size_t(markers));
  for (Index m = 0; m < markers; ++m) c.marker_names.push_back("v" + std::to_string(m));
  return c;
}
}  // namespace detail

/// A dense synthetic capture of `markers` markers (names "v0", "v1", ...) over `frames`
/// frames at 60 Hz; positions in mm, size = [frames, 3 * markers]. Throws invalid_input
/// "synth.size" unless markers >= 1 and frames >= 2.
inline Capture synthesize_dense(Index markers, Index frames, std::uint64_t seed) {
  if (markers < 1 || frames < 2)
    throw invalid_input("synth.size", "synthesize_dense: need at least 1 marker and 2 frames, got " +
                                          std::to_string(markers) + " markers and " +
                                          std::to_string(frames) + " frames");
  constexpr int sources = 16;
  constexpr double pi = 3.14159265358979323846;
  detail::DenseRng rng{seed * 0x2545f4914f6cdd1dull + 0x5eed};
  Capture c = detail::generated_capture("synthesize_dense", markers, frames, seed);

  // Latent motions: motion[a] size = [frames, sources], mm, zero at frame 0.
  Eigen::MatrixXd centre(2, sources), motion[3];
  for (int l = 0; l < sources; ++l) centre(0, l) = rng.uniform(), centre(1, l) = rng.uniform();
  for (auto& mo : motion) {
    mo.resize(frames, sources);
    for (int l = 0; l < sources; ++l) {
      double amp[3], freq[3], phase[3];
      for (int h = 0; h < 3; ++h)
        amp[h] = 1 + 5 * rng.uniform(), freq[h] = 0.05 + 0.95 * rng.uniform(), phase[h] = 2 * pi * rng.uniform();
      for (Index t = 0; t < frames; ++t) {
        double v = 0;
        for (int h = 0; h < 3; ++h)
          v += amp[h] * (std::sin(2 * pi * freq[h] * double(t) / c.frame_rate + phase[h]) - std::sin(phase[h]));
        mo(t, l) = v;
      }
    }
  }
  c.positions.resize(frames, 3 * markers);
  Eigen::VectorXd w(sources);
  for (Index m = 0; m < markers; ++m) {
    const double u = rng.uniform(), v = rng.uniform();
    for (int l = 0; l < sources; ++l) {
      const double du = u - centre(0, l), dv = v - centre(1, l);
      w(l) = std::exp(-(du * du + dv * dv) / (2 * 0.1 * 0.1));
    }
    w /= w.sum();  // a convex mix: every marker moves, led by its nearest sources
    const double rest[3] = {140 * u - 70, 180 * v - 90,
                            60 - 160 * ((u - 0.5) * (u - 0.5) + (v - 0.5) * (v - 0.5))};
    for (int a = 0; a < 3; ++a) {
      auto col = c.positions.col(3 * m + a);
      col.noalias() = motion[a] * w;
      for (Index t = 0; t < frames; ++t) col(t) += rest[a] + 0.02 * (rng.uniform() - 0.5);
    }
  }
  return c;
}

/// Moves every frame of `c` rigidly, as a head moves on the neck: frame t is rotated about a
/// pivot 100 mm behind the sheet's centre (70, 90, -100) mm by `degrees` * (sin(0.7 t / 60 s),
/// 0.6 sin(0.45 t / 60 s), 0.3 sin(0.25 t / 60 s)) about x, y, z, then shifted by `mm` *
/// (sin(0.3 t / 60 s), 0.5 sin(0.2 t / 60 s), 0.2 sin(0.1 t / 60 s)); zero at frame 0. For
/// the stabilisation benchmarks and tests: stabilising must undo it. degrees default = 8,
/// mm default = 10. Missing samples stay missing.
inline void add_rigid_head_motion(Capture& c, double degrees = 8.0, double mm = 10.0) {
  constexpr double pi = 3.14159265358979323846;
  const Eigen::Vector3d pivot(70, 90, -100);
  for (Index t = 0; t < c.frames(); ++t) {
    const double s = double(t) / 60.0, rad = degrees * pi / 180.0;
    const double ax = rad * std::sin(0.7 * s), ay = 0.6 * rad * std::sin(0.45 * s), az = 0.3 * rad * std::sin(0.25 * s);
    const Eigen::Matrix3d rx = (Eigen::Matrix3d() << 1, 0, 0, 0, std::cos(ax), -std::sin(ax), 0, std::sin(ax), std::cos(ax)).finished();
    const Eigen::Matrix3d ry = (Eigen::Matrix3d() << std::cos(ay), 0, std::sin(ay), 0, 1, 0, -std::sin(ay), 0, std::cos(ay)).finished();
    const Eigen::Matrix3d rz = (Eigen::Matrix3d() << std::cos(az), -std::sin(az), 0, std::sin(az), std::cos(az), 0, 0, 0, 1).finished();
    const Eigen::Matrix3d R = rz * ry * rx;
    const Eigen::Vector3d shift = mm * Eigen::Vector3d(std::sin(0.3 * s), 0.5 * std::sin(0.2 * s), 0.2 * std::sin(0.1 * s));
    for (Index m = 0; m < c.markers(); ++m) {
      if (!c.present(t, m)) continue;
      c.positions.block<1, 3>(t, 3 * m) = (R * (c.point(t, m) - pivot) + pivot + shift).transpose();
    }
  }
}

}  // namespace optimark
