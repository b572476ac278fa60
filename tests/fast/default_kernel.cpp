// Tests of fast/default_kernel.hpp: SimdCovariance is the default kernel of correlation(),
// LayoutOptimizer and the evaluation, and the default gives the seed method's layouts: the
// same clusters as RankUpdateCovariance (the previous default) and correlations within 1e-12
// in double, on the built-in capture and on the real AnimFace takes (Facial motion-capture
// data by Miguel Ramos Carretero (AnimFace, Bournemouth University, 2019), CC BY-SA 4.0;
// skipped when ../shared/data is absent).
#include <optimark/clean/stabilize.hpp>
#include <optimark/eval/protocol.hpp>
#include <optimark/fast/default_kernel.hpp>
#include <optimark/io/maya_ascii.hpp>
#include <optimark/layout.hpp>
#include <optimark/synth/face.hpp>

#include <cmath>
#include <doctest/doctest.h>
#include <type_traits>

#include "test_support.hpp"

namespace {
using Seed = optimark::SeedClustering;
using RankUpdateLayout = optimark::LayoutOptimizer<double, optimark::PearsonSum, Seed, optimark::RankUpdateCovariance>;

/// Same regions, same clusters (assignment and representatives), correlations within `tol`.
void check_same_layout(const optimark::LayoutResult& a, const optimark::LayoutResult& b, double tol) {
  REQUIRE(a.regions.size() == b.regions.size());
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    const auto& x = a.regions[r];
    const auto& y = b.regions[r];
    CAPTURE(x.name);
    CHECK(x.name == y.name);
    CHECK(x.clustering.assignment == y.clustering.assignment);
    REQUIRE(x.clustering.clusters.size() == y.clustering.clusters.size());
    for (std::size_t k = 0; k < x.clustering.clusters.size(); ++k)
      CHECK(x.clustering.clusters[k].representative == y.clustering.clusters[k].representative);
    CHECK(std::abs(x.mean_correlation - y.mean_correlation) <= tol);
    CHECK(std::abs(x.threshold - y.threshold) <= tol);
    CHECK(x.displacement == y.displacement);
  }
  REQUIRE(a.layout.size() == b.layout.size());
  for (std::size_t k = 0; k < a.layout.size(); ++k) {
    CHECK(a.layout[k].marker == b.layout[k].marker);
    CHECK(a.layout[k].position == b.layout[k].position);
  }
}

/// The similarity matrices of both kernels on every region, entrywise within `tol`.
void check_same_similarity(const optimark::Capture& c, const optimark::RegionMap& map, double tol) {
  const auto regions = optimark::resolve_regions(c, map);
  const auto a = RankUpdateLayout().analyze(c, regions);
  const auto b = optimark::LayoutOptimizer<>().analyze(c, regions);
  REQUIRE(a.size() == b.size());
  for (std::size_t r = 0; r < a.size(); ++r) CHECK((a[r].similarity - b[r].similarity).cwiseAbs().maxCoeff() <= tol);
}
}  // namespace

TEST_SUITE("default_kernel") {
  TEST_CASE("SimdCovariance is the default kernel everywhere") {
    static_assert(std::is_same<optimark::DefaultKernel, optimark::SimdCovariance>::value);
    static_assert(std::is_same<decltype(optimark::LayoutOptimizer<>().kernel()), const optimark::SimdCovariance&>::value ||
                  std::is_same<decltype(optimark::LayoutOptimizer<>().kernel()), optimark::SimdCovariance&>::value);
    const optimark::LayoutOptimizer<> o({}, {}, {}, optimark::SimdCovariance(3));
    CHECK(o.kernel().threads() == 3);
    const std::string expected = std::string("simd-") + optimark::simd::isa_name(optimark::simd::detect_isa());
    CHECK(optimark::kernel_description(o.kernel()) == expected);
    CHECK(optimark::kernel_description(optimark::RankUpdateCovariance{}) == "rank-update");
    const auto synth = optimark::synthesize_face();
    CHECK(optimark::compute_layout(synth.capture, synth.regions).kernel == expected);
    CHECK(RankUpdateLayout().run(synth.capture, synth.regions).kernel == "rank-update");
  }

  TEST_CASE("the defaulted correlation() equals the explicit SimdCovariance and the naive definition") {
    const auto synth = optimark::synthesize_face();
    const auto regions = optimark::resolve_regions(synth.capture, synth.regions);
    for (const auto& region : regions.regions) {
      const auto s = optimark::sample_region<double>(synth.capture, region, 5);
      const optimark::Matrix<double> def = optimark::correlation(s);
      CHECK(def == optimark::correlation(s, optimark::PearsonSum{}, optimark::SimdCovariance{}));
      const optimark::Matrix<double> ref = optimark::correlation(s, optimark::PearsonSum{}, optimark::NaiveCovariance{});
      CHECK((def - ref).cwiseAbs().maxCoeff() <= 1e-12);
      const auto per_axis = optimark::pearson_per_axis(s);
      for (std::size_t a = 0; a < 3; ++a) CHECK(per_axis[a] == optimark::pearson_per_axis(s, optimark::SimdCovariance{})[a]);
    }
  }

  TEST_CASE("the evaluation's similarity uses the kernel it is given - any thread count the same") {
    const auto synth = optimark::synthesize_face();
    const auto a = optimark::prepare_evaluation(synth.capture, synth.regions);
    const auto b = optimark::prepare_evaluation(synth.capture, synth.regions, {}, optimark::SimdCovariance(2));
    const auto c = optimark::prepare_evaluation(synth.capture, synth.regions, {}, optimark::RankUpdateCovariance{});
    CHECK(a.similarity == b.similarity);
    CHECK((a.similarity - c.similarity).cwiseAbs().maxCoeff() <= 1e-12);
  }

  TEST_CASE("the default kernel's layout is the rank-update kernel's on the built-in capture") {
    const auto synth = optimark::synthesize_face();
    optimark::LayoutParameters p;
    for (double f : {0.8, 1.0, 1.2, 1.5}) {
      p.refinement = f;
      CAPTURE(f);
      check_same_layout(RankUpdateLayout(p).run(synth.capture, synth.regions),
                        optimark::LayoutOptimizer<>(p).run(synth.capture, synth.regions), 1e-12);
    }
    p.refinement = 1.0;
    p.target_count = 20;
    check_same_layout(RankUpdateLayout(p).run(synth.capture, synth.regions),
                      optimark::LayoutOptimizer<>(p).run(synth.capture, synth.regions), 1e-12);
    check_same_similarity(synth.capture, synth.regions, 1e-12);
  }

  TEST_CASE("two threads give the bitwise layout of one") {
    const auto synth = optimark::synthesize_face();
    const auto one = optimark::LayoutOptimizer<>({}, {}, {}, optimark::SimdCovariance(1)).analyze(
        synth.capture, optimark::resolve_regions(synth.capture, synth.regions));
    const auto two = optimark::LayoutOptimizer<>({}, {}, {}, optimark::SimdCovariance(2)).analyze(
        synth.capture, optimark::resolve_regions(synth.capture, synth.regions));
    REQUIRE(one.size() == two.size());
    for (std::size_t r = 0; r < one.size(); ++r) {
      CHECK(one[r].similarity == two[r].similarity);
      CHECK(one[r].mean_correlation == two[r].mean_correlation);
    }
  }

  TEST_CASE("the default kernel's layout is the rank-update kernel's on the AnimFace takes") {
    for (const char* take : {"CheeksMoCap.ma", "EyebrowsMoCap.ma", "JawMoCap.ma", "NoseMoCap.ma"}) {
      const auto path = optimark_test::shared_data(std::string("animface-mocap/") + take);
      if (path.empty()) return;
      CAPTURE(take);
      const optimark::Capture raw = optimark::io::read_maya_ascii(path.string()).capture;
      const optimark::RegionMap regions = optimark::regions_by_prefix(raw);
      const optimark::Capture stable = optimark::stabilize(raw).capture;
      for (const optimark::Capture* c : {&raw, &stable}) {
        check_same_layout(RankUpdateLayout().run(*c, regions), optimark::LayoutOptimizer<>().run(*c, regions), 1e-12);
        check_same_similarity(*c, regions, 1e-12);
      }
    }
  }
}
