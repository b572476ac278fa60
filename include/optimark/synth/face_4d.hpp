// A dense synthetic capture with a real 4D face's statistics: a few broad, smooth expression
// modes over a dense surface, for the tests and benchmarks of the seed method at density.
//
//   optimark::Capture c = optimark::synthesize_4d_face(35709, 67, 3);
//   // c.positions size = [67, 3 * 35709], mm; column 3m + a = marker m, axis a; no NaN
//
// Why a second generator. synthesize_dense (dense.hpp) mixes 16 narrow latent sources: its
// markers correlate little (mean per-axis-summed correlation 0.35) and 2-3 principal modes
// carry 90-99 % of its variance. A real face moves in a few broad, smooth modes that reach far
// across it, so its markers correlate strongly (measured on a fitted 35,709-vertex 4D face
// reconstruction: mean summed correlation 1.70 of 3, 14 % of pairs above 2.6, 4 / 6 / 11
// principal modes for 90 / 95 / 99 % of the variance), and the seed method behaves differently
// there: its clusters are broad, and its target-count search sees huge counts at factors just
// above the ones that give few. This generator reproduces those statistics
// (tests/synth/face_4d.cpp measures them, from their definitions, on several seeds).
//
// Model. Markers lie on the sheet of synthesize_dense (140 x 180 mm, curved 40 mm in depth) at
// seeded random sheet coordinates (u, v) in [0, 1]^2. 16 expression modes l = 0..15 sit on a
// jittered 4 x 4 grid of the sheet; mode l's field is a broad Gaussian bump (sigma 0.2-0.4
// sheet units) times a unit direction that turns smoothly across the sheet
// (d_l + G_l (x - c_l), normalised), scaled to 1 mm RMS over the markers. Its activation over
// time is a sum of three Gaussian pulses (widths 4-14 frames) at random times; the 16
// activations are centred and made orthonormal over the frames (a thin QR), so that the
// modes are independent and their strengths are set by the amplitudes 4 mm * 0.85^l alone,
// then shifted to be zero at frame 0 (the rest pose). Marker m's motion is the sum of the
// modes' fields at m times their activations, plus 0.02 mm of uniform noise per sample. With
// fewer frames than modes, only the first (frames) activations are kept (the rest are zero).
// Same (markers, frames, seed), same capture, bit for bit, from one build; a build for another
// vector width (-march) may differ in the last bits, since Eigen's QR and sums follow it
// (measured: an AVX-512 and an SSE2 build of the 35,709 x 67 capture differ from byte 930,884
// of its CSV on).
#pragma once

#include <Eigen/Core>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "../errors.hpp"
#include "../types.hpp"
#include "dense.hpp"

namespace optimark {

/// A dense capture with a real 4D face's statistics (see above): `markers` markers (names "v0",
/// "v1", ...) over `frames` frames at 60 Hz; positions in mm, size = [frames, 3 * markers].
/// Throws invalid_input "synth.size" unless markers >= 1 and frames >= 2.
inline Capture synthesize_4d_face(Index markers, Index frames, std::uint64_t seed) {
  if (markers < 1 || frames < 2)
    throw invalid_input("synth.size", "synthesize_4d_face: need at least 1 marker and 2 frames, got " +
                                          std::to_string(markers) + " markers and " +
                                          std::to_string(frames) + " frames");
  constexpr int modes = 16, pulses = 3;
  constexpr double pi = 3.14159265358979323846;
  constexpr double decay = 0.85, amplitude_mm = 4.0, noise_mm = 0.02, direction_turn = 0.7, jitter = 0.1;
  detail::DenseRng rng{seed * 0x9e3779b97f4a7c15ull + 0x4dface};
  const auto normal = [&rng] {  // Box-Muller: one standard normal per two uniforms
    const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * pi * u2);
  };
  Capture c = detail::generated_capture("synthesize_4d_face", markers, frames, seed);

  // The sheet coordinates first, so that a marker's place does not depend on the mode count.
  Eigen::MatrixXd uv(2, markers);
  for (Index m = 0; m < markers; ++m) uv(0, m) = rng.uniform(), uv(1, m) = rng.uniform();

  // Each mode's field, size = [3, markers] per mode, 1 mm RMS; and its raw activation.
  Eigen::MatrixXd field[modes], activation(frames, modes);
  for (int l = 0; l < modes; ++l) {
    const double cu = (l % 4 + 0.5) / 4 + jitter * (rng.uniform() - 0.5);
    const double cv = (l / 4 + 0.5) / 4 + jitter * (rng.uniform() - 0.5);
    const double sigma = 0.2 + 0.2 * rng.uniform();
    Eigen::Vector3d d(normal(), normal(), normal());
    d /= d.norm();
    Eigen::Matrix<double, 3, 2> g;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 2; ++j) g(i, j) = direction_turn * normal();
    field[l].resize(3, markers);
    for (Index m = 0; m < markers; ++m) {
      const Eigen::Vector2d x(uv(0, m) - cu, uv(1, m) - cv);
      const Eigen::Vector3d dir = (d + g * x).normalized();
      field[l].col(m) = std::exp(-x.squaredNorm() / (2 * sigma * sigma)) * dir;
    }
    field[l] /= std::sqrt(field[l].squaredNorm() / double(markers));
    activation.col(l).setZero();
    for (int h = 0; h < pulses; ++h) {
      const double t0 = rng.uniform() * double(frames), w = 4 + 10 * rng.uniform(), a = normal();
      for (Index t = 0; t < frames; ++t)
        activation(t, l) += a * std::exp(-(double(t) - t0) * (double(t) - t0) / (2 * w * w));
    }
  }
  // Independent activations: centred, orthonormal over the frames (thin QR, signs fixed so that
  // R has a positive diagonal), scaled to unit RMS and to the mode's strength, zero at frame 0.
  activation.rowwise() -= activation.colwise().mean();
  const Index kept = std::min<Index>(modes, frames);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(activation);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(frames, kept);
  for (Index l = 0; l < kept; ++l)
    if (qr.matrixQR()(l, l) < 0) q.col(l) = -q.col(l);
  Eigen::MatrixXd strength(frames, modes);
  strength.setZero();
  for (Index l = 0; l < kept; ++l)
    strength.col(l) = (q.col(l).array() - q(0, l)) * (std::sqrt(double(frames)) * amplitude_mm * std::pow(decay, double(l)));

  c.positions.resize(frames, 3 * markers);
  for (Index m = 0; m < markers; ++m) {
    const double u = uv(0, m), v = uv(1, m);
    const double rest[3] = {140 * u - 70, 180 * v - 90, 60 - 160 * ((u - 0.5) * (u - 0.5) + (v - 0.5) * (v - 0.5))};
    for (int a = 0; a < 3; ++a) {
      auto col = c.positions.col(3 * m + a);
      col.setConstant(rest[a]);
      for (int l = 0; l < modes; ++l) col += field[l](a, m) * strength.col(l);
      for (Index t = 0; t < frames; ++t) col(t) += noise_mm * (rng.uniform() - 0.5);
    }
  }
  return c;
}

}  // namespace optimark
