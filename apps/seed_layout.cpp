#include "seed_layout.hpp"

namespace optimark_cli {
namespace {

template <typename Scalar, typename Metric>
optimark::LayoutResult run_layout(const optimark::Capture& c, const optimark::RegionMap& map,
                                  const optimark::LayoutParameters& p, int threads) {
  return optimark::LayoutOptimizer<Scalar, Metric>(p, {}, {}, optimark::SimdCovariance(threads)).run(c, map);
}

template <typename Scalar>
optimark::LayoutResult run_metric(const std::string& metric, const optimark::Capture& c,
                                  const optimark::RegionMap& map, const optimark::LayoutParameters& p, int threads) {
  if (metric == "pearson-mean") return run_layout<Scalar, optimark::PearsonMean>(c, map, p, threads);
  if (metric == "rv") return run_layout<Scalar, optimark::RvCoefficient>(c, map, p, threads);
  return run_layout<Scalar, optimark::PearsonSum>(c, map, p, threads);
}

}  // namespace

optimark::LayoutResult seed_layout(const std::string& scalar, const std::string& metric, const optimark::Capture& c,
                                   const optimark::RegionMap& map, const optimark::LayoutParameters& p, int threads) {
  return scalar == "float" ? run_metric<float>(metric, c, map, p, threads) : run_metric<double>(metric, c, map, p, threads);
}

}  // namespace optimark_cli
