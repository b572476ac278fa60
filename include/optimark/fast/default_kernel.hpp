// The default covariance kernel, and the forms of pearson_per_axis() and correlation() that
// use it when no kernel is named.
//
//   auto R = optimark::correlation(sample);                          // PearsonSum, SimdCovariance
//   auto R = optimark::correlation(sample, optimark::PearsonMean{}); // same kernel
//   auto R = optimark::correlation(sample, optimark::PearsonSum{}, optimark::RankUpdateCovariance{});
//
// Why here and not in correlation.hpp. The core stage (correlation.hpp) defines the
// correlation for any kernel and must not include a later stage; the fast kernel lives in
// fast/. So the core entry points take the kernel as an argument, and the defaulted forms are
// declared in the first stage that sees both, this header (pulled in by fast.hpp, layout.hpp
// and optimark.hpp). A translation unit that includes only correlation.hpp and names no kernel
// gets a compile error ("no matching function ... candidate expects 3 arguments"), never a
// silently different kernel. RankUpdateCovariance (covariance.hpp) stays the core's plain
// Eigen kernel and NaiveCovariance the reference both are tested against.
#pragma once

#include <string>
#include <type_traits>

#include "../correlation.hpp"
#include "../sample.hpp"
#include "simd_covariance.hpp"

namespace optimark {

/// The kernel of LayoutOptimizer, correlation() and the evaluation when none is named:
/// SimdCovariance (run-time dispatch: AVX-512, AVX2 or the portable loops; 1 thread).
using DefaultKernel = SimdCovariance;

/// The three per-axis correlation matrices of a region sample, with the default kernel.
template <typename Scalar>
AxisCorrelations<Scalar> pearson_per_axis(const RegionSample<Scalar>& sample) {
  return pearson_per_axis(sample, DefaultKernel{});
}

/// A region's consolidated correlation under `metric` (default PearsonSum), with the default
/// kernel.
template <typename Metric = PearsonSum, typename Scalar>
typename Metric::template result_type<Scalar> correlation(const RegionSample<Scalar>& sample,
                                                          const Metric& metric = {}) {
  return correlation(sample, metric, DefaultKernel{});
}

/// What a kernel calls itself in reports: SimdCovariance "simd-" + the instruction set the
/// dispatch chose ("simd-avx512", "simd-avx2", "simd-portable"); others their `name`.
template <typename Kernel>
std::string kernel_description(const Kernel& kernel) {
  if constexpr (std::is_same<Kernel, SimdCovariance>::value)
    return std::string(Kernel::name) + "-" + simd::isa_name(kernel.isa());
  else
    return Kernel::name;
}

}  // namespace optimark
