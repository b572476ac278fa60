// The one random generator: SplitMix64 (Steele, Lea & Flood 2014). Its output is fixed by
// its definition (integer arithmetic only), so a seed gives the same numbers on every
// platform, unlike <random>'s distributions. Used by the random baseline (select/baselines.hpp)
// and the built-in capture's generator (synth/detail/synth_random.hpp).
#pragma once

#include <cstdint>

namespace optimark {
namespace detail {

/// The next 64-bit word of the sequence; advances `state`.
inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace detail
}  // namespace optimark
