// Numerical hardening of the correlation stage (method.md steps 3-5): large offsets,
// near-constant axes, float against double, and exactly collinear columns. Tolerances are
// stated per check, with what limits them.
#include <doctest/doctest.h>

#include <optimark/optimark.hpp>
#include <optimark/clean/gap_fill.hpp>
#include <optimark/clean/pairwise.hpp>
#include <optimark/synth/face.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "test_support.hpp"

using namespace optimark;

namespace {

/// Eight markers in three motion groups plus noise-like detail, T frames, mm.
Capture grouped_capture(Index frames, double offset) {
  Capture c;
  const Index M = 8;
  for (Index m = 0; m < M; ++m) c.marker_names.push_back("m" + std::to_string(m));
  c.positions.resize(frames, 3 * M);
  for (Index t = 0; t < frames; ++t)
    for (Index m = 0; m < M; ++m)
      for (int a = 0; a < 3; ++a) {
        const double s = 0.05 * double(t);
        // Per-marker amplitude and phase: no two similarities tie exactly (a tie broken by
        // rounding would change an assignment without any numerical problem).
        const double group = (1.0 + 0.07 * double(m)) * std::sin(s * double(m % 3 + 1) + double(a) + 0.05 * double(m));
        const double own = 0.3 * std::cos(1.7 * s * double(m + 1) + 0.5 * double(a));
        c.positions(t, 3 * m + a) = offset + 20.0 * double(m) + 3.0 * group + own;
      }
  c.source = "grouped";
  return c;
}

template <typename Scalar>
Matrix<Scalar> region_similarity(const Capture& c, Index stride = 1) {
  const ResolvedRegions rr = resolve_regions(c, RegionMap::single(c));
  const RegionSample<Scalar> s = sample_region<Scalar>(c, rr.regions[0], stride);
  return correlation(s);
}

std::set<std::string> layout_names(const LayoutResult& r) {
  std::set<std::string> out;
  for (const auto& m : r.layout) out.insert(m.name);
  return out;
}

}  // namespace

TEST_SUITE("hardening") {
  TEST_CASE("numerics: a 1e6 mm offset changes neither the correlations nor the clusters (double)") {
    const Capture near = grouped_capture(400, 0.0), far = grouped_capture(400, 1e6);
    const Matrix<double> Rn = region_similarity<double>(near), Rf = region_similarity<double>(far);
    // The offset costs log10(1e6 / 3 mm) ~ 5.5 of double's 16 digits in the data; the
    // centring removes it before the product. 1e-8 on a [-3, 3] scale leaves margin.
    const double diff = (Rn - Rf).cwiseAbs().maxCoeff();
    MESSAGE("max |R(offset 0) - R(offset 1e6)| in double: " << diff);
    CHECK(diff < 1e-8);
    LayoutParameters p;
    p.stride = 1;
    const LayoutResult a = compute_layout(near, RegionMap::single(near), p);
    const LayoutResult b = compute_layout(far, RegionMap::single(far), p);
    CHECK(a.regions[0].clustering.assignment == b.regions[0].clustering.assignment);
    CHECK(layout_names(a) == layout_names(b));
    CHECK(a.regions[0].mean_correlation == doctest::Approx(b.regions[0].mean_correlation).epsilon(1e-9));
  }

  TEST_CASE("numerics: a 1e6 mm offset in float: quantised input - bounded correlation error") {
    // float holds 1e6 mm to 0.0625 mm (2^-4): the cast in sample_region happens before the
    // centring, so an offset costs float the digits the centring would have kept. Here the
    // motions are ~3 mm, so the error is visible but bounded; documented, not hidden.
    const Capture near = grouped_capture(400, 0.0), far = grouped_capture(400, 1e6);
    const Matrix<double> Rd = region_similarity<double>(near);
    const Matrix<float> Rn = region_similarity<float>(near), Rf = region_similarity<float>(far);
    const double near_err = (Rn.cast<double>() - Rd).cwiseAbs().maxCoeff();
    const double far_err = (Rf.cast<double>() - Rd).cwiseAbs().maxCoeff();
    MESSAGE("float max |R - R_double|: offset 0 " << near_err << ", offset 1e6 " << far_err);
    CHECK(near_err < 1e-4);
    CHECK(far_err < 0.05);
    CHECK(Rf.allFinite());
    CHECK(Rf.cwiseAbs().maxCoeff() <= 3.0f);
  }

  TEST_CASE("numerics: near-constant axes: finite correlations in [-1 1] in double - zero-variance rule in float") {
    const Index N = 300;
    Matrix<double> X(N, 4);
    for (Index t = 0; t < N; ++t) {
      const double s = std::sin(0.1 * double(t)), u = std::cos(0.23 * double(t));
      X(t, 0) = 100.0 + 1e-10 * s;          // relative spread 1e-12
      X(t, 1) = 100.0 + 2e-10 * s;          // the same motion, twice as large
      X(t, 2) = 100.0 - 1e-10 * s + 1e-11 * u;  // mostly the opposite motion
      X(t, 3) = 50.0 + 10.0 * u;            // an ordinary axis
    }
    SUBCASE("double: rank-update and naive kernels") {
      RankUpdateCovariance fast;
      NaiveCovariance naive;
      for (const Matrix<double>& r : {pearson(X, fast), pearson(X, naive)}) {
        CHECK(r.allFinite());
        CHECK(r.maxCoeff() <= 1.0);
        CHECK(r.minCoeff() >= -1.0);
        // 1e-10 of motion on 100 mm keeps ~6 significant digits after centring in double.
        CHECK(r(0, 1) == doctest::Approx(1.0).epsilon(1e-4));
        CHECK(r(0, 2) < -0.9);
      }
    }
    SUBCASE("float: 100 + 1e-10 is 100: constant columns -> 0 with the others - 1 on the diagonal") {
      const Matrix<float> Xf = X.cast<float>();
      CHECK(Xf.col(0).maxCoeff() == Xf.col(0).minCoeff());
      RankUpdateCovariance fast;
      const Matrix<float> r = pearson(Xf, fast);
      CHECK(r.allFinite());
      for (Index j = 0; j < 4; ++j)
        for (Index i = 0; i < 3; ++i) CHECK(r(i, j) == (i == j ? 1.0f : 0.0f));
      CHECK(r(3, 3) == 1.0f);
    }
  }

  TEST_CASE("numerics: exactly collinear columns at a 1e6 offset stay clamped to [-1 1]") {
    const Index N = 257;  // odd size, no SIMD-friendly multiple
    Matrix<double> X(N, 5);
    for (Index t = 0; t < N; ++t) {
      const double v = 1e6 + 0.001 * double((t * 7919) % 1000);  // 0..1 mm on top of 1e6
      X(t, 0) = v;
      X(t, 1) = v;                    // identical: r = 1 exactly in exact arithmetic
      X(t, 2) = 2.0 * v - 1e6;        // scaled copy
      X(t, 3) = -v + 2e6;             // mirrored copy: r = -1
      X(t, 4) = 1e6 + 0.5 * std::sin(double(t));
    }
    RankUpdateCovariance fast;
    NaiveCovariance naive;
    for (const Matrix<double>& r : {pearson(X, fast), pearson(X, naive), pearson_pairwise_complete(X)}) {
      CHECK(r.allFinite());
      CHECK(r.maxCoeff() <= 1.0);
      CHECK(r.minCoeff() >= -1.0);
      CHECK(r(0, 1) == doctest::Approx(1.0).epsilon(1e-9));
      CHECK(r(0, 2) == doctest::Approx(1.0).epsilon(1e-9));
      CHECK(r(0, 3) == doctest::Approx(-1.0).epsilon(1e-9));
    }
    const Matrix<float> Xf = X.cast<float>();
    for (const Matrix<float>& r : {pearson(Xf, fast), pearson(Xf, naive)}) {
      CHECK(r.allFinite());
      CHECK(r.maxCoeff() <= 1.0f);
      CHECK(r.minCoeff() >= -1.0f);
    }
  }

  TEST_CASE("numerics: float and double layouts of the built-in capture") {
    // The CLI's --scalar float. Quantified: the largest similarity difference over all
    // regions, and how many layout markers differ (reported; asserted to be few).
    const SynthCapture synth = synthesize_face();
    LayoutParameters p;  // defaults: stride 5, refinement 1
    const LayoutResult d = LayoutOptimizer<double>(p).run(synth.capture, synth.regions);
    const LayoutResult f = LayoutOptimizer<float>(p).run(synth.capture, synth.regions);
    const ResolvedRegions rr = resolve_regions(synth.capture, synth.regions);
    double max_diff = 0;
    for (const ResolvedRegion& region : rr.regions) {
      const Matrix<double> Rd = correlation(sample_region<double>(synth.capture, region, p.stride));
      const Matrix<float> Rf = correlation(sample_region<float>(synth.capture, region, p.stride));
      max_diff = std::max(max_diff, (Rf.cast<double>() - Rd).cwiseAbs().maxCoeff());
    }
    const std::set<std::string> a = layout_names(d), b = layout_names(f);
    std::size_t only_one = 0;
    for (const auto& n : a) only_one += b.count(n) ? 0 : 1;
    for (const auto& n : b) only_one += a.count(n) ? 0 : 1;
    MESSAGE("built-in capture: " << a.size() << " markers (double), " << b.size() << " (float); "
                                 << only_one << " in one layout only; max |R_float - R_double| = " << max_diff);
    CHECK(max_diff < 1e-4);
    CHECK(only_one <= 2);
    CHECK(std::abs(double(a.size()) - double(b.size())) <= 1);
  }
}
