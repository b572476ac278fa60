// A downstream program: include the umbrella header, lay out a tiny capture, check the answer.
#include <optimark/optimark.hpp>

#include <iostream>

int main() {
  optimark::Capture capture;
  capture.marker_names = {"a", "b", "c"};
  capture.positions.resize(4, 9);
  for (int t = 0; t < 4; ++t)
    for (int c = 0; c < 9; ++c) capture.positions(t, c) = (c / 3 == 2 ? -1.0 : 1.0) * t * t + c;
  optimark::LayoutParameters params;
  params.stride = 1;
  const auto result = optimark::compute_layout(capture, optimark::RegionMap::single(capture), params);
  std::cout << "optimark " << optimark::version_string << ": " << result.layout.size()
            << " marker(s)\n";
  return result.layout.empty() ? 1 : 0;
}
