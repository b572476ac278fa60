// A metric policy written outside the library: the *worst* axis decides (R = min over axes),
// so two markers count as similar only when they move together along every axis.
// It plugs into LayoutOptimizer like the built-in PearsonSum. The minimum is not a per-axis
// weighted sum (it has no axis_weights()), so it has no matrix-free path: a region above
// LayoutParameters::matrix_free_threshold is refused (parameters.matrix_free_metric).
#include <optimark/optimark.hpp>
#include <optimark/synth/face.hpp>

#include <cstdio>

struct PearsonMinAxis {
  static constexpr const char* name = "pearson-min-axis";
  template <typename Scalar>
  using result_type = optimark::Matrix<Scalar>;
  template <typename Scalar>
  result_type<Scalar> consolidate(optimark::AxisCorrelations<Scalar> r) const {
    return r[0].cwiseMin(r[1]).cwiseMin(r[2]);
  }
};
static_assert(optimark::is_consolidating_metric<PearsonMinAxis, double>::value, "drives a layout");

int main() {
  const optimark::SynthCapture dense = optimark::synthesize_face();
  optimark::LayoutParameters params;
  const auto sum = optimark::compute_layout(dense.capture, dense.regions, params);
  const auto min = optimark::LayoutOptimizer<double, PearsonMinAxis>(params).run(dense.capture, dense.regions);
  std::printf("%-18s %10s %10s\n", "region", "sum", "min-axis");
  for (std::size_t r = 0; r < sum.regions.size(); ++r)
    std::printf("%-18s %10zu %10zu\n", sum.regions[r].name.c_str(), sum.regions[r].clustering.clusters.size(),
                min.regions[r].clustering.clusters.size());
  std::printf("metric '%s': %zu markers; pearson-sum: %zu\n", min.metric.c_str(), min.layout.size(), sum.layout.size());
  // The seam is real when the custom metric ran and produced a full clustering.
  return min.metric == "pearson-min-axis" && !min.layout.empty() ? 0 : 1;
}
