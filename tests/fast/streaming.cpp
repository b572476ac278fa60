// Tests of fast/streaming.hpp: chunked accumulation and merges equal the one-shot result, merge is
// associative to rounding, serialisation round-trips exactly, the zero-variance rule and
// listwise deletion hold, and the correlation equals pearson_per_axis.
#include <optimark/fast/streaming.hpp>
#include <optimark/synth/dense.hpp>

#include <doctest/doctest.h>

#include "test_support.hpp"

using optimark::Index;

namespace {
double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}
/// A capture's positions [T, 3m], offset 1e6 mm from the origin, marker 2 frozen.
Eigen::MatrixXd positions(Index m, Index t, std::uint64_t seed) {
  Eigen::MatrixXd p = optimark::synthesize_dense(m, t, seed).positions.array() + 1e6;
  p.col(6).setConstant(1e6 + 0.25);
  p.col(7).setConstant(1e6 - 3);
  p.col(8).setConstant(1e6);
  return p;
}
}  // namespace

TEST_SUITE("streaming") {
  TEST_CASE("chunks and merges equal the one-shot result") {
    const Index m = 23, t = 1000;
    const Eigen::MatrixXd p = positions(m, t, 4);
    optimark::CorrelationAccumulator<double> whole(m), chunked(m), a(m), b(m), c(m);
    whole.add(p);
    for (Index t0 = 0; t0 < t; t0 += 137) chunked.add(p.middleRows(t0, std::min<Index>(137, t - t0)));
    a.add(p.topRows(300));
    b.add(p.middleRows(300, 451));
    c.add(p.bottomRows(249));
    auto ab_c = a;
    ab_c.merge(b);
    ab_c.merge(c);
    auto bc = b;
    bc.merge(c);
    auto a_bc = a;
    a_bc.merge(bc);
    for (const auto* acc : {&chunked, &ab_c, &a_bc}) {
      CHECK(acc->count() == t);
      for (int ax = 0; ax < 3; ++ax) {
        CHECK(rel(acc->mean(ax), whole.mean(ax)) <= 1e-12);
        CHECK(rel(acc->covariance(ax), whole.covariance(ax)) <= 1e-12);
        CHECK(rel(acc->correlation(ax), whole.correlation(ax)) <= 1e-12);
      }
    }
    for (int ax = 0; ax < 3; ++ax) CHECK(rel(ab_c.covariance(ax), a_bc.covariance(ax)) <= 1e-12);  // associative to rounding
  }

  TEST_CASE("the correlation equals pearson_per_axis with the zero-variance rule") {
    const Index m = 15, t = 400;
    const Eigen::MatrixXd p = positions(m, t, 2);
    optimark::CorrelationAccumulator<double> acc(m);
    for (Index t0 = 0; t0 < t; t0 += 100) acc.add(p.middleRows(t0, 100));
    optimark::RegionSample<double> s;
    for (int a = 0; a < 3; ++a) {
      s.axis[std::size_t(a)].resize(t, m);
      for (Index j = 0; j < m; ++j) s.axis[std::size_t(a)].col(j) = p.col(3 * j + a);
    }
    const auto ref = optimark::pearson_per_axis(s, optimark::NaiveCovariance());
    const auto got = acc.correlation();
    for (std::size_t a = 0; a < 3; ++a) {
      CHECK((got[a] - ref[a]).cwiseAbs().maxCoeff() <= 1e-9);  // the naive reference centres at 1e6 mm
      for (Index i = 0; i < m; ++i) CHECK(got[a](i, 2) == (i == 2 ? 1.0 : 0.0));  // marker 2 frozen
    }
    // a column constant within each chunk but at different values is not constant
    optimark::CorrelationAccumulator<double> x(1), y(1);
    x.add(Eigen::MatrixXd::Constant(4, 3, 1.0));
    y.add(Eigen::MatrixXd::Constant(4, 3, 2.0));
    x.merge(y);
    CHECK(x.covariance(0)(0, 0) == doctest::Approx(0.25));
  }

  TEST_CASE("serialise and deserialise round-trip exactly and merge") {
    const Index m = 9;
    const Eigen::MatrixXd p = positions(m, 300, 6);
    optimark::CorrelationAccumulator<double> a(m), b(m), whole(m);
    a.add(p.topRows(120));
    b.add(p.bottomRows(180));
    whole.add(p);
    const std::string text = a.serialize();
    const auto back = optimark::CorrelationAccumulator<double>::deserialize(text);
    CHECK(back.serialize() == text);
    CHECK(back.count() == 120);
    auto merged = optimark::CorrelationAccumulator<double>::deserialize(b.serialize());
    merged.merge(back);
    for (int ax = 0; ax < 3; ++ax) CHECK(rel(merged.correlation(ax), whole.correlation(ax)) <= 1e-12);
    CHECK_THROWS_WITH_AS(optimark::CorrelationAccumulator<double>::deserialize("nonsense"),
                         doctest::Contains("streaming.parse"), optimark::parse_error);
    CHECK_THROWS_AS(optimark::CorrelationAccumulator<double>::deserialize(text.substr(0, text.size() / 2)),
                    optimark::parse_error);
  }

  TEST_CASE("rows with a missing sample are dropped and sizes are checked") {
    Eigen::MatrixXd p = positions(4, 50, 1);
    Eigen::MatrixXd q = p;
    q(10, 5) = std::nan("");
    optimark::CorrelationAccumulator<float> acc(4), ref(4);
    acc.add(q);
    Eigen::MatrixXd kept(49, 12);
    kept << p.topRows(10), p.bottomRows(39);
    ref.add(kept);
    CHECK(acc.dropped() == 1);
    CHECK(acc.count() == 49);
    CHECK(acc.correlation(1) == ref.correlation(1));
    CHECK_THROWS_WITH_AS(acc.add(Eigen::MatrixXd::Zero(3, 5)), doctest::Contains("streaming.size"),
                         optimark::invalid_input);
    optimark::CorrelationAccumulator<float> other(5);
    CHECK_THROWS_AS(acc.merge(other), optimark::invalid_input);
  }
}
