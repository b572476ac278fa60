// Tests of fast/simd_covariance.hpp: every instruction set and accumulation mode against the naive
// reference on awkward sizes, offsets of 1e6 mm and constant columns; threads bitwise
// deterministic; the fused path detected by pearson_per_axis; identical clusters in
// LayoutOptimizer.
#include <optimark/layout.hpp>
#include <optimark/fast/simd_covariance.hpp>
#include <optimark/synth/dense.hpp>

#include <cstdint>
#include <doctest/doctest.h>

#include "test_support.hpp"

using optimark::Index;
using optimark::simd::Isa;

namespace {
/// A region sample [n, m] per axis: shared smooth motion plus noise, around `offset` mm, with
/// columns 2 (all axes) and 5 (y only) constant when they exist.
template <typename Scalar>
optimark::RegionSample<Scalar> random_sample(Index n, Index m, double offset, std::uint64_t seed) {
  optimark::detail::DenseRng rng{seed};
  optimark::RegionSample<Scalar> s;
  for (int a = 0; a < 3; ++a) {
    auto& x = s.axis[std::size_t(a)];
    x.resize(n, m);
    for (Index j = 0; j < m; ++j) {
      const double base = offset + 200 * (rng.uniform() - 0.5), gain = 10 * (rng.uniform() - 0.5);
      for (Index t = 0; t < n; ++t)
        x(t, j) = Scalar(base + gain * std::sin(0.05 * double(t) + 0.3 * double(j)) + (rng.uniform() - 0.5));
      if (j == 2 || (j == 5 && a == 1)) x.col(j).setConstant(Scalar(base));
    }
  }
  return s;
}

template <typename Scalar>
double max_error(const optimark::AxisCorrelations<Scalar>& a, const optimark::AxisCorrelations<Scalar>& b) {
  double e = 0;
  for (std::size_t k = 0; k < 3; ++k) e = std::max(e, double((a[k] - b[k]).cwiseAbs().maxCoeff()));
  return e;
}

std::vector<Isa> isas() {
  std::vector<Isa> out{Isa::portable};
  if (optimark::simd::resolve_isa(Isa::avx2) == Isa::avx2) out.push_back(Isa::avx2);
  if (optimark::simd::resolve_isa(Isa::avx512) == Isa::avx512) out.push_back(Isa::avx512);
  return out;
}

/// The zero-variance rule must hold exactly: constant column j correlates exactly 0 with the
/// others and exactly 1 with itself.
template <typename Scalar>
void check_constant_columns(const optimark::AxisCorrelations<Scalar>& r, Index m) {
  for (std::size_t a = 0; a < 3; ++a)
    for (Index j : {Index(2), Index(5)}) {
      if (j >= m || (j == 5 && a != 1)) continue;
      for (Index i = 0; i < m; ++i) {
        CHECK(r[a](i, j) == Scalar(i == j ? 1 : 0));
        CHECK(r[a](j, i) == Scalar(i == j ? 1 : 0));
      }
    }
}
}  // namespace

TEST_SUITE("simd_covariance") {
  TEST_CASE_TEMPLATE("fused correlation agrees with the naive reference on awkward sizes", Scalar, double, float) {
    // The naive reference is computed once per shape (it dominates the time, and more so
    // under the sanitizers), then every instruction set and accumulation is checked against it.
    for (Index m : {1, 7, 141, 1023})
      for (Index n : {2, 3, 601})
        for (double offset : {0.0, 1e6}) {
          if (m == 1023 && n != 601) continue;  // time
          if (std::is_same<Scalar, float>::value && offset == 1e6 && n > 3) continue;  // float cannot hold the signal at 1e6 mm
          const auto s = random_sample<Scalar>(n, m, offset, std::uint64_t(m * 1000 + n));
          optimark::NaiveCovariance naive;
          const auto ref = optimark::pearson_per_axis(s, naive);
          check_constant_columns(ref, m);
          for (Isa isa : isas())
            for (auto acc : {optimark::Accumulation::native, optimark::Accumulation::double_precision}) {
              if (m == 1023 && isa == Isa::portable) continue;  // time
              if (std::is_same<Scalar, double>::value && acc != optimark::Accumulation::native) continue;
              CAPTURE(optimark::simd::isa_name(isa));
              CAPTURE(m);
              CAPTURE(n);
              CAPTURE(offset);
              optimark::SimdCovariance kernel(1, acc, isa);
              REQUIRE(kernel.isa() == isa);
              const auto got = optimark::pearson_per_axis(s, kernel);
              const double tol = std::is_same<Scalar, double>::value ? 1e-10
                                 : acc == optimark::Accumulation::native ? 2e-4 : 1e-6;
              CHECK(max_error(got, ref) <= tol);
              check_constant_columns(got, m);
            }
        }
  }

  TEST_CASE_TEMPLATE("signed zeros are constant and one moved frame is not", Scalar, double, float) {
    // The packers decide "some shifted value is non-zero" from the OR of the values' bits
    // with the sign masked off: -0.0 must count as zero, a single non-zero frame anywhere
    // (in the vector part or the scalar tail of a block) as motion.
    for (Index n : {37, 300}) {
      auto s = random_sample<Scalar>(n, 20, 0.0, std::uint64_t(n));
      for (auto& x : s.axis) {
        for (Index t = 0; t < n; ++t) x(t, 3) = (t % 2) ? Scalar(-0.0) : Scalar(0.0);
        x.col(4).setZero();
        x(n - 1, 4) = Scalar(0.5);  // the last frame: the scalar tail when n % 8 != 0
        x.col(6).setConstant(Scalar(-0.0));
        x(17, 6) = Scalar(-0.25);   // inside the vector part
      }
      const auto ref = optimark::pearson_per_axis(s, optimark::NaiveCovariance());
      for (Isa isa : isas()) {
        CAPTURE(optimark::simd::isa_name(isa));
        CAPTURE(n);
        optimark::SimdCovariance kernel(1, optimark::Accumulation::native, isa);
        const auto got = optimark::pearson_per_axis(s, kernel);
        const double tol = std::is_same<Scalar, double>::value ? 1e-10 : 2e-4;
        CHECK(max_error(got, ref) <= tol);
        for (std::size_t a = 0; a < 3; ++a)
          for (Index i = 0; i < 20; ++i) CHECK(got[a](i, 3) == Scalar(i == 3 ? 1 : 0));
        // Columns 4 and 6 move: their correlations with the others are not forced to 0
        // (max_error above compares them with the reference; here that they are not zero).
        CHECK(std::abs(double(ref[0](4, 0))) > 1e-3);
        CHECK(std::abs(double(got[0](4, 0))) > 1e-3);
        CHECK(std::abs(double(got[0](6, 0))) > 1e-3);
      }
    }
  }

  TEST_CASE_TEMPLATE("compute() gives the population covariance of one axis", Scalar, double, float) {
    for (Isa isa : isas())
      for (Index m : {1, 7, 141})
        for (Index n : {2, 3, 601}) {
          const auto s = random_sample<Scalar>(n, m, 1000.0, 7);
          optimark::Matrix<Scalar> ref, got;
          optimark::NaiveCovariance().compute(s.axis[0], ref);
          optimark::SimdCovariance kernel(1, optimark::Accumulation::native, isa);
          kernel.compute(s.axis[0], got);
          REQUIRE(got.rows() == m);
          const double scale = double(ref.cwiseAbs().maxCoeff()) + 1e-300;
          const double tol = std::is_same<Scalar, double>::value ? 1e-12 : 1e-5;
          CHECK(double((got - ref).cwiseAbs().maxCoeff()) / scale <= tol);
          CHECK(got == got.transpose());
          // through pearson(): the kernel interface path
          const auto r = optimark::pearson(s.axis[0], kernel);
          optimark::NaiveCovariance naive;
          const auto rr = optimark::pearson(s.axis[0], naive);
          CHECK(double((r - rr).cwiseAbs().maxCoeff()) <= (std::is_same<Scalar, double>::value ? 1e-10 : 2e-4));
        }
  }

  TEST_CASE_TEMPLATE("a frame-major (C-order) layout read in place gives the column-major results bit for bit", Scalar,
                     double, float) {
    // numpy's default (T, M, 3) layout: element (t, j, a) at t * 3M + 3j + a, packed straight
    // from each frame's row on AVX-512 (masked loads: the last panel's and the last frame's
    // values end the array) and gathered first elsewhere; and a (T, M, 4) layout (ld 4, e.g.
    // homogeneous coordinates), always gathered. Every instruction set, accumulation and team
    // must give exactly what the column-major read of the same values gives: panel widths of
    // 1 .. 17 columns, frame counts with and without a tail past a multiple of 8, a constant
    // column (the exact zero-variance flag).
    for (Index m : {1, 7, 8, 9, 17, 141, 600})
      for (Index n : {2, 9, 601})
        for (Index lw : {3, 4}) {
          auto s = random_sample<Scalar>(n, m, 500.0, std::uint64_t(7 * m + n));
          if (m > 2) s.axis[1].col(m - 2).setConstant(Scalar(12.5));
          CAPTURE(lw);
          std::vector<Scalar> c_order(std::size_t(n * m * lw), Scalar(-1));
          for (Index t = 0; t < n; ++t)
            for (Index j = 0; j < m; ++j)
              for (int a = 0; a < 3; ++a) c_order[std::size_t(t * lw * m + lw * j + a)] = s.axis[std::size_t(a)](t, j);
          const Scalar* strided[3] = {c_order.data(), c_order.data() + 1, c_order.data() + 2};
          const Index ld_strided[3] = {lw, lw, lw};
          const Scalar* columns[3] = {s.axis[0].data(), s.axis[1].data(), s.axis[2].data()};
          const Index ld_columns[3] = {n, n, n};
          for (Isa isa : isas())
            for (auto acc : {optimark::Accumulation::native, optimark::Accumulation::double_precision})
              for (int threads : {1, 2}) {
                if (std::is_same<Scalar, double>::value && acc != optimark::Accumulation::native) continue;
                CAPTURE(optimark::simd::isa_name(isa));
                CAPTURE(m);
                CAPTURE(n);
                CAPTURE(threads);
                optimark::SimdCovariance kernel(threads, acc, isa);
                const auto want = kernel.fused_correlation(columns, ld_columns, n, m);
                const auto got = kernel.fused_correlation(strided, ld_strided, n, m, lw * m);
                for (std::size_t k = 0; k < 3; ++k) CHECK(got[k] == want[k]);
              }
        }
    const Scalar x[6] = {};
    const Scalar* d[3] = {x, x + 1, x + 2};
    const Index ld[3] = {3, 3, 3};
    CHECK_THROWS_WITH(optimark::SimdCovariance().fused_correlation(d, ld, 2, 1, 0), doctest::Contains("simd_covariance.size"));
  }

  TEST_CASE("float products take blocks of 512 frames from 1024 markers, and keep their accuracy") {
    // The default block (Engine::block_frames_for): 256 frames below 1024 markers, 512 from
    // there for float products; double products, and float data accumulated in double, keep 256.
    for (Index m : {1000, 1030}) {
      CAPTURE(m);
      const auto s = random_sample<float>(700, m, 1000.0, 3);
      optimark::Matrix<float> by_default, fixed;
      optimark::SimdCovariance kernel(1);
      kernel.compute(s.axis[0], by_default);
      optimark::SimdCovariance set(1);
      set.set_block_frames(m >= 1024 ? 512 : 256);
      set.compute(s.axis[0], fixed);
      CHECK(by_default == fixed);
      optimark::SimdCovariance other(1);
      other.set_block_frames(m >= 1024 ? 256 : 512);
      other.compute(s.axis[0], fixed);
      CHECK_FALSE(by_default == fixed);  // the block is what the rule says, not either
      // Accuracy against the naive definition, as for 256-frame blocks.
      optimark::NaiveCovariance naive;
      const optimark::Matrix<float> r = optimark::pearson(s.axis[0], kernel), rr = optimark::pearson(s.axis[0], naive);
      CHECK(double((r - rr).cwiseAbs().maxCoeff()) <= 2e-4);
    }
    const auto d = random_sample<double>(700, 1030, 1000.0, 3);
    optimark::Matrix<double> by_default, fixed;
    optimark::SimdCovariance kernel(1), set(1);
    set.set_block_frames(256);
    kernel.compute(d.axis[0], by_default);
    set.compute(d.axis[0], fixed);
    CHECK(by_default == fixed);
  }

  TEST_CASE("the fused path is detected") {
    CHECK(optimark::has_fused_correlation<optimark::SimdCovariance, double>::value);
    CHECK(optimark::has_fused_correlation<optimark::SimdCovariance, float>::value);
    CHECK_FALSE(optimark::has_fused_correlation<optimark::RankUpdateCovariance, double>::value);
    CHECK_FALSE(optimark::has_fused_correlation<optimark::NaiveCovariance, float>::value);
  }

  TEST_CASE_TEMPLATE("one and two threads give bitwise identical results", Scalar, double, float) {
    for (Index m : {7, 141, 700}) {
      const auto s = random_sample<Scalar>(601, m, 500.0, 11);
      optimark::SimdCovariance one(1), two(2), three(3);
      const auto a = optimark::pearson_per_axis(s, one);
      const auto b = optimark::pearson_per_axis(s, two);
      const auto c = optimark::pearson_per_axis(s, three);
      for (std::size_t k = 0; k < 3; ++k) {
        CHECK(a[k] == b[k]);
        CHECK(a[k] == c[k]);
      }
    }
  }

  TEST_CASE("packing inside the micro-kernels gives the bits of packing between them") {
    // Engine::overlaps_packing: the rule. Only the AVX-512 double kernels have the packing
    // kernels; 384 KiB of panels a phase is 192 markers at 256 frames.
    optimark::detail::simd::Engine<double> engine;
    const double* none[3] = {nullptr, nullptr, nullptr};
    const Index ld[3] = {0, 0, 0};
    engine.sweep(none, ld, 3, 0, 1, Isa::portable, 1);
    CHECK_FALSE(engine.overlaps_packing(true, 1));
    if (optimark::simd::resolve_isa(Isa::avx512) != Isa::avx512) return;
    engine.sweep(none, ld, 3, 0, 1, Isa::avx512, 1);
    CHECK(engine.overlaps_packing(true, 24 * 256 * 8));  // in place: column-major or C-order
    CHECK_FALSE(engine.overlaps_packing(true, 24 * 256 * 8 + 1));
    CHECK_FALSE(engine.overlaps_packing(false, 1));
    engine.overlap_packing = false;
    CHECK_FALSE(engine.overlaps_packing(true, 1));
    optimark::detail::simd::Engine<float> single;
    single.sweep(static_cast<const float* const*>(nullptr), ld, 3, 0, 1, Isa::avx512, 1);
    CHECK_FALSE(single.overlaps_packing(true, 1));

    // The results, bit for bit, and against the naive definition: frames that are not a
    // multiple of 8 or of the block (the steps' tails), a first and last panel of padding
    // (m = 1, 9, 141), blocks of 8 and 24 frames (a phase with no step to run beside it, and
    // many phases), and teams that split the panels unevenly.
    for (Index m : {1, 9, 141, 192})
      for (Index n : {3, 8, 255, 601}) {
        const auto s = random_sample<double>(n, m, 1e3, std::uint64_t(m * 7 + n));
        const auto ref = optimark::pearson_per_axis(s, optimark::NaiveCovariance());
        std::vector<double> c_order(std::size_t(n * m * 3));
        for (Index t = 0; t < n; ++t)
          for (Index j = 0; j < m; ++j)
            for (int a = 0; a < 3; ++a) c_order[std::size_t(t * 3 * m + 3 * j + a)] = s.axis[std::size_t(a)](t, j);
        for (Index block : {Index(0), Index(8), Index(24)})
          for (int threads : {1, 2, 3}) {
            CAPTURE(m);
            CAPTURE(n);
            CAPTURE(block);
            CAPTURE(threads);
            optimark::SimdCovariance inside(threads, optimark::Accumulation::native, Isa::avx512), between(inside);
            between.set_overlap_packing(false);
            REQUIRE(inside.overlap_packing());
            REQUIRE_FALSE(between.overlap_packing());
            if (block > 0) inside.set_block_frames(block), between.set_block_frames(block);
            const auto a = optimark::pearson_per_axis(s, inside);
            const auto b = optimark::pearson_per_axis(s, between);
            for (std::size_t k = 0; k < 3; ++k) CHECK(a[k] == b[k]);
            CHECK(max_error(a, ref) <= 1e-10);
            check_constant_columns(a, m);
            // The same values as a C-order (T, M, 3) array, read in place (pack_eight_rows3_d).
            const Index ld3[3] = {3, 3, 3};
            const double* rows[3] = {c_order.data(), c_order.data() + 1, c_order.data() + 2};
            const auto c = inside.fused_correlation(rows, ld3, n, m, 3 * m);
            const auto d = between.fused_correlation(rows, ld3, n, m, 3 * m);
            for (std::size_t k = 0; k < 3; ++k) CHECK((c[k] == a[k] && d[k] == a[k]));
          }
      }
  }

  TEST_CASE_TEMPLATE("the blocked finalisation on a team: covariance and correlation above 512 markers", Scalar, double, float) {
    // From 512 markers the results are written by the sweep's team in blocks of 8 rows (and
    // advised into huge pages): both triangles, every entry, equal to one thread's bitwise and
    // to the naive definition; m = 517 leaves partial blocks and a partial column tile.
    const Index m = 517;
    const auto s = random_sample<Scalar>(301, m, 250.0, 5);
    for (Isa isa : isas()) {
      CAPTURE(optimark::simd::isa_name(isa));
      optimark::Matrix<Scalar> ref, c1, c2;
      optimark::NaiveCovariance().compute(s.axis[1], ref);
      optimark::SimdCovariance one(1, optimark::Accumulation::native, isa), two(2, optimark::Accumulation::native, isa);
      one.compute(s.axis[1], c1);
      two.compute(s.axis[1], c2);
      CHECK(c1 == c2);
      CHECK(c1 == c1.transpose());
      const double scale = double(ref.cwiseAbs().maxCoeff());
      CHECK(double((c1 - ref).cwiseAbs().maxCoeff()) / scale <= (std::is_same<Scalar, double>::value ? 1e-12 : 1e-5));
      const auto r1 = optimark::pearson_per_axis(s, one), r2 = optimark::pearson_per_axis(s, two);
      const auto rr = optimark::pearson_per_axis(s, optimark::NaiveCovariance());
      for (std::size_t a = 0; a < 3; ++a) {
        CHECK(r1[a] == r2[a]);
        CHECK(r1[a] == r1[a].transpose());
        CHECK(r1[a].diagonal().isOnes());
      }
      CHECK(max_error(r1, rr) <= (std::is_same<Scalar, double>::value ? 1e-10 : 2e-4));
    }
  }

  TEST_CASE("workspace reuse across sizes gives the same results as a fresh kernel") {
    optimark::SimdCovariance reused;
    for (Index m : {141, 7, 300, 1}) {
      const auto s = random_sample<double>(333, m, 100.0, std::uint64_t(m));
      optimark::SimdCovariance fresh;
      const auto a = optimark::pearson_per_axis(s, reused);
      const auto b = optimark::pearson_per_axis(s, fresh);
      for (std::size_t k = 0; k < 3; ++k) CHECK(a[k] == b[k]);
      // A copy of a used kernel (its workspace, the tile store among it, copied) and one
      // assigned over a fresh kernel's compute the same.
      optimark::SimdCovariance copied(reused), assigned;
      assigned = reused;
      const auto c = optimark::pearson_per_axis(s, copied);
      const auto d = optimark::pearson_per_axis(s, assigned);
      for (std::size_t k = 0; k < 3; ++k) CHECK((c[k] == b[k] && d[k] == b[k]));
    }
  }

  TEST_CASE("bad settings throw") {
    CHECK_THROWS_AS(optimark::SimdCovariance(0), optimark::invalid_input);
    optimark::SimdCovariance k;
    CHECK_THROWS_WITH_AS(k.set_block_frames(4), doctest::Contains("simd_covariance.block_frames"),
                         optimark::invalid_input);
  }

  TEST_CASE_TEMPLATE("LayoutOptimizer with SimdCovariance yields the clusters of RankUpdateCovariance", Scalar, double, float) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const optimark::Capture capture = optimark::synthesize_dense(180, 400, seed);
      const auto regions = optimark::RegionMap::single(capture);
      optimark::LayoutParameters params;
      params.stride = 2;
      for (double f : {0.9, 1.0, 1.2}) {
        params.refinement = f;
        using Seed = optimark::SeedClustering;
        const auto a = optimark::LayoutOptimizer<Scalar, optimark::PearsonSum, Seed, optimark::RankUpdateCovariance>(params).run(capture, regions);
        const auto b = optimark::LayoutOptimizer<Scalar, optimark::PearsonSum, Seed, optimark::SimdCovariance>(params).run(capture, regions);
        REQUIRE(a.regions.size() == b.regions.size());
        CHECK(a.regions[0].clustering.assignment == b.regions[0].clustering.assignment);
        REQUIRE(a.layout.size() == b.layout.size());
        for (std::size_t k = 0; k < a.layout.size(); ++k) CHECK(a.layout[k].marker == b.layout[k].marker);
      }
    }
  }
}
