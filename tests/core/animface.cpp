// The method on the real AnimFace takes (41 markers on both sides of a real face, 60 Hz, real
// rigid head motion; Facial motion-capture data by Miguel Ramos Carretero (AnimFace,
// Bournemouth University, 2019), CC BY-SA 4.0): what head stabilisation does to the mean
// correlations and to the layout, and how far mirrored right-side markers land from the
// real left-side ones. Skipped, with a printed reason, when ../shared/data is absent.
#include <optimark/io/maya_ascii.hpp>
#include <optimark/layout.hpp>
#include <optimark/rig/mirror.hpp>
#include <optimark/regions.hpp>
#include <optimark/clean/stabilize.hpp>

#include <cstdio>
#include <doctest/doctest.h>

#include "test_support.hpp"

using optimark::Index;

namespace {
const char* kTakes[] = {"CheeksMoCap.ma", "EyebrowsMoCap.ma", "JawMoCap.ma", "NoseMoCap.ma"};
const std::vector<std::string> kMidline = {"ForeHead_M", "Eyebrow_Center", "NoseTop", "NoseHead",
                                           "Mouth_Up", "Mouth_Down", "Chin"};

double region_mean(const optimark::LayoutResult& r, const std::string& name) {
  for (const auto& region : r.regions)
    if (region.name == name) return region.mean_correlation;
  FAIL("no region " << name);
  return 0;
}
}  // namespace

TEST_SUITE("animface") {
  TEST_CASE("stabilisation removes the head motion that inflates correlations") {
    // Rigid head motion moves every marker together, so without stabilisation the skin over
    // bone (forehead, brows) correlates almost perfectly (R near its maximum 3). After a rigid
    // alignment on the most rigid markers, what is left is facial motion: the forehead's mean
    // correlation must fall by a large margin in every take, and the residual of the rigid
    // fit stays in the low millimetres (skin slides a little over bone).
    for (const char* take : kTakes) {
      const auto path = optimark_test::shared_data(std::string("animface-mocap/") + take);
      if (path.empty()) return;
      const optimark::Capture raw = optimark::io::read_maya_ascii(path.string()).capture;
      const optimark::RegionMap regions = optimark::regions_by_prefix(raw);
      const optimark::StabilizeResult st = optimark::stabilize(raw);
      const auto before = optimark::compute_layout(raw, regions);
      const auto after = optimark::compute_layout(st.capture, regions);
      const double f0 = region_mean(before, "forehead"), f1 = region_mean(after, "forehead");
      const double e0 = region_mean(before, "eyebrow"), e1 = region_mean(after, "eyebrow");
      std::printf("%-17s forehead mean corr %.2f -> %.2f, eyebrow %.2f -> %.2f, layout %zu -> %zu markers, "
                  "rigid-fit RMS %.2f mm on %zu markers\n",
                  take, f0, f1, e0, e1, before.layout.size(), after.layout.size(), st.report.rms_residual_mm,
                  st.report.markers.size());
      CAPTURE(take);
      CHECK(f0 > 2.4);
      CHECK(f1 < f0 - 0.8);
      CHECK(e1 < e0 - 0.5);
      CHECK(st.report.rms_residual_mm < 2.0);
      CHECK(st.report.frames_unaligned == 0);
    }
  }

  TEST_CASE("mirrored right-side markers land near the real left-side ones") {
    // The plane is fitted to the seven midline markers only, so the left/right pairs are an
    // independent check: reflect every right marker (rest frame, after stabilisation) and
    // measure the distance to its real left twin. A real face is not exactly symmetric and
    // markers are glued by hand: measured here, about 1 cm on average (the right-side markers
    // sit ~5 mm farther from the midline than their left twins); the plane fitted to the pairs
    // themselves does better, as it must, and the two planes agree within a few degrees.
    for (const char* take : kTakes) {
      const auto path = optimark_test::shared_data(std::string("animface-mocap/") + take);
      if (path.empty()) return;
      const optimark::Capture c = optimark::stabilize(optimark::io::read_maya_ascii(path.string()).capture).capture;
      const auto pairs = optimark::find_side_pairs(c);
      REQUIRE(pairs.size() == 17);
      const auto plane = optimark::plane_from_midline(c, kMidline, 0);
      const auto by_pairs = optimark::plane_from_pairs(c, pairs, 0);
      double sum = 0, worst = 0, sum_pairs = 0;
      for (const auto& p : pairs) {
        const double d = (plane.reflect(c.point(0, p.right)) - c.point(0, p.left)).norm();
        sum += d;
        worst = std::max(worst, d);
        sum_pairs += (by_pairs.reflect(c.point(0, p.right)) - c.point(0, p.left)).norm();
      }
      const double angle = std::acos(std::min(1.0, std::abs(plane.normal.dot(by_pairs.normal)))) * 180 / M_PI;
      const double mean = sum / double(pairs.size()), mean_pairs = sum_pairs / double(pairs.size());
      std::printf("%-17s midline plane (fit RMS %.2f mm): mirrored right -> real left mean %.2f mm, max %.2f mm "
                  "over %zu pairs; plane from the pairs: mean %.2f mm, %.2f deg from the midline plane\n",
                  take, plane.rms_mm, mean, worst, pairs.size(), mean_pairs, angle);
      CAPTURE(take);
      CHECK(mean < 15.0);
      CHECK(worst < 25.0);
      CHECK(angle < 10.0);
      CHECK(mean_pairs < mean);
    }
  }
}
