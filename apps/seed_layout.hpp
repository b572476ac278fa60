// The seed method's layout (docs/method.md) for `optimark layout`, at the precision and with
// the metric the command names, on the SIMD kernel with `threads` threads.
// Its own file so that the six LayoutOptimizer instantiations (2 scalars x 3 metrics) can be
// placed in whichever unity file balances the tool's build (apps/CMakeLists.txt).
#pragma once

#include <string>

#include <optimark/layout.hpp>

namespace optimark_cli {

/// `scalar`: "double" or "float"; `metric`: "pearson-sum", "pearson-mean" or "rv".
optimark::LayoutResult seed_layout(const std::string& scalar, const std::string& metric, const optimark::Capture& c,
                                   const optimark::RegionMap& map, const optimark::LayoutParameters& p, int threads);

}  // namespace optimark_cli
