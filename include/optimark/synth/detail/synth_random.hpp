// Deterministic random numbers and elementary functions for the built-in capture
// (optimark/synth.hpp). Users never include this file.
//
// Why not <random> and <cmath>: std::normal_distribution and friends are
// implementation-defined, and std::sin / std::log differ in the last bit between C libraries.
// Everything here is integer arithmetic or a fixed sequence of IEEE-exact operations
// (+, -, *, /, sqrt, floor, frexp/ldexp), so the same seed gives the same bits everywhere.
#pragma once

#include <cmath>
#include <cstdint>

#include "../../select/random.hpp"
#include "synth_fp_begin.hpp"

namespace optimark {
namespace detail {
namespace synth {

constexpr double kPi = 3.141592653589793238462643383279502884;

/// Horner's rule, highest order first: (((c[0] r2 + c[1]) r2 + c[2]) ...) + c[n-1], in that
/// order (a subtracted coefficient is a negative one: x - y and x + (-y) round alike).
inline double horner(const double* c, int n, double r2) {
  double p = c[0];
  for (int i = 1; i < n; ++i) p = p * r2 + c[i];
  return p;
}

/// sin and cos of x (radians), accurate to ~1 ulp for |x| < 1e5.
/// Cody-Waite reduction by pi/2 (three-part constant), then Taylor polynomials on
/// [-pi/4, pi/4] up to r^17 (sin) and r^18 (cos): the first omitted terms are below 1e-17.
inline void sincos(double x, double& s, double& c) {
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPio2Hi = 1.57079632673412561417e+00;   // first 33 bits of pi/2
  constexpr double kPio2Mid = 6.07710050630396597660e-11;  // next 33 bits
  constexpr double kPio2Lo = 2.02226624879595063154e-21;   // pi/2 - Hi - Mid
  const double k = std::floor(x * kTwoOverPi + 0.5);
  const double r = ((x - k * kPio2Hi) - k * kPio2Mid) - k * kPio2Lo;
  const double r2 = r * r;
  // sin r = r + r r2 (-1/3! + r2/5! - ...), cos r = 1 - r2 (1/2! - r2/4! + ...): the
  // coefficients from 1/17! and 1/18! down.
  static constexpr double sin_c[8] = {1.0 / 355687428096000.0, -1.0 / 1307674368000.0, 1.0 / 6227020800.0,
                                      -1.0 / 39916800.0,       1.0 / 362880.0,         -1.0 / 5040.0,
                                      1.0 / 120.0,             -1.0 / 6.0};
  static constexpr double cos_c[9] = {1.0 / 6402373705728000.0, -1.0 / 20922789888000.0, 1.0 / 87178291200.0,
                                      -1.0 / 479001600.0,       1.0 / 3628800.0,         -1.0 / 40320.0,
                                      1.0 / 720.0,              -1.0 / 24.0,             0.5};
  const double sr = r + r * r2 * horner(sin_c, 8, r2);
  const double cr = 1.0 - r2 * horner(cos_c, 9, r2);
  const long quadrant = static_cast<long>(k) & 3;  // k's sign is handled by & on two's complement
  switch (quadrant) {
    case 0:
      s = sr;
      c = cr;
      break;
    case 1:
      s = cr;
      c = -sr;
      break;
    case 2:
      s = -sr;
      c = -cr;
      break;
    default:
      s = -cr;
      c = sr;
      break;
  }
}
inline double sin(double x) {
  double s, c;
  sincos(x, s, c);
  return s;
}
inline double cos(double x) {
  double s, c;
  sincos(x, s, c);
  return c;
}

/// Natural logarithm of x > 0 (finite), accurate to ~1 ulp.
/// x = m * 2^e with m in [sqrt(1/2), sqrt(2)); log m = 2 atanh(s), s = (m-1)/(m+1), |s| < 0.172.
inline double log(double x) {
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // ln 2, first 32 bits
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  int e = 0;
  double m = std::frexp(x, &e);  // m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    e -= 1;
  }
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  double p = 1.0 / 23.0;
  for (int k = 21; k >= 3; k -= 2) p = p * s2 + 1.0 / k;
  const double log_m = 2.0 * s + 2.0 * s * s2 * p;
  const double de = static_cast<double>(e);
  return de * kLn2Hi + (log_m + de * kLn2Lo);
}

/// xoshiro256** 1.0 (Blackman & Vigna 2018), seeded through SplitMix64, with uniform and
/// Box-Muller normal variates built on it.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t sm = seed;
    for (auto& word : s_) word = splitmix64(sm);
  }
  /// A generator for an independent purpose (noise, gaps, head motion, ...): changing one
  /// option never shifts the numbers another stream hands out.
  static Rng stream(std::uint64_t seed, std::uint64_t purpose) {
    std::uint64_t sm = seed ^ (0xD1B54A32D192ED03ull * (purpose + 1));
    return Rng(splitmix64(sm));
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi] (inclusive), hi - lo < 2^32. Multiply-shift, no modulo bias
  /// worth the name at these ranges.
  long uniform_int(long lo, long hi) {
    const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
    return lo + static_cast<long>(((next() >> 32) * span) >> 32);
  }
  /// Standard normal variate (Box-Muller; the second of each pair is kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    const double radius = std::sqrt(-2.0 * synth::log(u1));
    double s, c;
    sincos(2.0 * kPi * u2, s, c);
    spare_ = radius * s;
    has_spare_ = true;
    return radius * c;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace synth
}  // namespace detail
}  // namespace optimark

#include "synth_fp_end.hpp"
