// The README recipe: lay out the built-in dense capture and print the layout.
#include <optimark/optimark.hpp>
#include <optimark/synth/face.hpp>

#include <cstdio>

int main() {
  // 1. A capture (positions [T, 3*M] in mm, NaN = missing) and its regions.
  optimark::SynthCapture dense = optimark::synthesize_face();
  // 2. Parameters: every 5th frame, threshold = 1.1 x mean correlation.
  optimark::LayoutParameters params;
  params.refinement = 1.1;
  // 3. Compute the layout, region by region.
  optimark::LayoutResult result = optimark::compute_layout(dense.capture, dense.regions, params);
  // 4. Read it: one marker per cluster, at its rest position.
  for (const optimark::LayoutMarker& m : result.layout)
    std::printf("%-12s %-18s %8.2f %8.2f %8.2f\n", m.name.c_str(), m.region.c_str(),
                m.position.x(), m.position.y(), m.position.z());
  std::printf("%zu of %lld markers\n", result.layout.size(),
              static_cast<long long>(dense.capture.markers()));
  return result.layout.empty() ? 1 : 0;
}
