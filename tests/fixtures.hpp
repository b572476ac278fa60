// Small captures shared by the core tests.
#pragma once

#include <optimark/types.hpp>

#include <array>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace fixtures {

/// A capture from per-marker trajectories: traj[m][a] = the values of axis a over frames.
inline optimark::Capture capture_from(const std::vector<std::string>& names,
                                      const std::vector<std::array<std::vector<double>, 3>>& traj) {
  optimark::Capture c;
  c.marker_names = names;
  c.source = "test";
  const auto frames = optimark::Index(traj.at(0)[0].size());
  c.positions.resize(frames, optimark::Index(3 * names.size()));
  for (std::size_t m = 0; m < names.size(); ++m)
    for (std::size_t a = 0; a < 3; ++a)
      for (optimark::Index t = 0; t < frames; ++t)
        c.positions(t, optimark::Index(3 * m + a)) = traj[m][a].at(std::size_t(t));
  return c;
}

/// The four-marker capture whose correlations are derived by hand in tests/core/correlation.cpp:
///   x: a = 0 1 2 3   b = 0 2 4 6   c = 3 2 1 0   d = 0 1 0 1
///   y: a = 5 5 5 5   b = 1 2 3 4   c = 1 2 3 4   d = 4 3 2 1
///   z: all four 0 1 2 3
inline optimark::Capture hand_capture() {
  return capture_from({"a", "b", "c", "d"},
                      {{{{0, 1, 2, 3}, {5, 5, 5, 5}, {0, 1, 2, 3}}},
                       {{{0, 2, 4, 6}, {1, 2, 3, 4}, {0, 1, 2, 3}}},
                       {{{3, 2, 1, 0}, {1, 2, 3, 4}, {0, 1, 2, 3}}},
                       {{{0, 1, 0, 1}, {4, 3, 2, 1}, {0, 1, 2, 3}}}});
}

/// Deterministic pseudo-random numbers (splitmix64), the same on every platform.
struct Rng {
  std::uint64_t state;
  explicit Rng(std::uint64_t seed) : state(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
};

/// A random capture with `groups` latent motions: marker m follows motion m % groups with
/// its own gain and noise, offset ~1000 mm from the origin (as real coordinates are).
inline optimark::Capture random_capture(optimark::Index markers, optimark::Index frames, std::uint64_t seed,
                                        int groups = 3) {
  Rng rng(seed);
  std::vector<std::vector<double>> motion(std::size_t(groups * 3), std::vector<double>(std::size_t(frames)));
  for (auto& mo : motion) {
    double v = 0;
    for (auto& x : mo) x = (v += rng.uniform() - 0.5);
  }
  optimark::Capture c;
  c.source = "random";
  c.positions.resize(frames, 3 * markers);
  for (optimark::Index m = 0; m < markers; ++m) {
    c.marker_names.push_back("m" + std::to_string(m));
    const double gain = 0.5 + rng.uniform();
    for (int a = 0; a < 3; ++a) {
      const double offset = 1000.0 * (rng.uniform() - 0.5);
      const auto& mo = motion[std::size_t((m % groups) * 3 + a)];
      for (optimark::Index t = 0; t < frames; ++t)
        c.positions(t, 3 * m + a) = offset + gain * mo[std::size_t(t)] + 0.3 * (rng.uniform() - 0.5);
    }
  }
  return c;
}

}  // namespace fixtures
