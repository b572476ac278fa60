// Leave-one-capture-out (eval/by_input.hpp): each capture from its own rest frame, pooled in
// order, one block per capture, the held-out capture choosing nothing; the statistics' bytes.
#include <doctest/doctest.h>

#include <optimark/compare/comparison.hpp>
#include <optimark/eval/by_input.hpp>
#include <Eigen/SVD>
#include <optimark/eval/nested.hpp>
#include <optimark/select/methods.hpp>
#include <optimark/select/registry.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "eval_support.hpp"

using namespace optimark;

namespace {

/// Captures of the same markers, different motion and a different face (an offset) each.
std::vector<InputStatistics> three_inputs(Index frames = 24, Index extra = 5) {
  std::vector<InputStatistics> out;
  for (unsigned s = 0; s < 3; ++s) {
    Capture c = eval_support::combination_capture(frames + Index(s), extra, 11 + s, 0.05);
    c.positions.array() += 100.0 * double(s);  // each actor's face elsewhere in the volume
    c.source = "take" + std::to_string(s);
    out.push_back(input_statistics(c, RegionMap::single(c), 1));
  }
  return out;
}

}  // namespace

TEST_CASE("input_statistics: each capture's displacements from its own first kept frame") {
  Capture c = eval_support::combination_capture(20, 2, 3);
  c.positions(0, 0) = std::numeric_limits<double>::quiet_NaN();  // frame 0 has a gap: frame 2 is the rest
  const InputStatistics s = input_statistics(c, RegionMap::single(c), 2);
  REQUIRE(s.frames.front() == 2);
  CHECK(s.frame_count() == 9);  // frames 2, 4, ..., 18
  CHECK(s.sampled_frames == 10);
  for (Index i = 0; i < s.frame_count(); ++i)
    for (Index col = 0; col < 3 * s.marker_count(); ++col)
      CHECK(s.displacement(i, col) == c.positions(s.frames[std::size_t(i)], col) - c.positions(2, col));
  CHECK(s.rest(1, 2) == c.positions(2, 5));
}

TEST_CASE("InputStatistics: serialize and deserialize give the same bytes and values - every cut refused") {
  InputStatistics s = three_inputs().front();
  s.preprocessing = R"({"stabilization":{"markers":["a"]}})";
  s.displacement(3, 4) = 1.0 / 3.0;  // a value no decimal text holds exactly
  const std::string bytes = s.serialize();
  const InputStatistics back = InputStatistics::deserialize(bytes);
  CHECK(back.serialize() == bytes);
  CHECK(back.markers == s.markers);
  CHECK(back.frames == s.frames);
  CHECK(back.preprocessing == s.preprocessing);
  CHECK((back.displacement.array() == s.displacement.array()).all());
  CHECK((back.rest.array() == s.rest.array()).all());
  for (std::size_t cut = 0; cut < bytes.size(); cut += 1 + cut / 3)
    CHECK_THROWS_WITH_AS(InputStatistics::deserialize(bytes.substr(0, cut)), doctest::Contains("optimark.archive.parse"),
                         parse_error);
  CHECK_THROWS_AS(InputStatistics::deserialize(bytes + "x"), parse_error);
  std::string bad = bytes;
  bad[3] = 'X';
  CHECK_THROWS_AS(InputStatistics::deserialize(bad), parse_error);
  // Found by fuzz/fuzz_input_statistics.cpp (a timeout): no markers, no frames and 2^40 columns
  // of nothing, which the reader looped over before it checked columns against markers.
  detail::ByteWriter w;
  w.out = detail::input_statistics_magic();
  w.text("x");
  w.f64(60);
  for (int i = 0; i < 5; ++i) w.u64(0);  // frames read, sampled, markers, regions, frames
  w.u64(std::uint64_t(1) << 40);        // columns
  CHECK_THROWS_WITH_AS(InputStatistics::deserialize(w.out), doctest::Contains("columns"), parse_error);
}

TEST_CASE("pool_inputs: rows stacked in the order given - the first rest pose plus each capture's displacements") {
  const std::vector<InputStatistics> in = three_inputs();
  const PooledInputs p = pool_inputs(in);
  REQUIRE(p.input_begin == std::vector<Index>{0, 24, 49, 75});
  CHECK(p.sources == std::vector<std::string>{"take0", "take1", "take2"});
  CHECK(p.capture.frames() == 75);
  for (Index c = 0; c < 3; ++c)
    for (Index i = 0; i < in[std::size_t(c)].frame_count(); ++i)
      for (Index j = 0; j < in[0].marker_count(); ++j)
        for (Index a = 0; a < 3; ++a)
          CHECK(p.capture.positions(p.input_begin[std::size_t(c)] + i, 3 * j + a) ==
                in[0].rest(j, a) + in[std::size_t(c)].displacement(i, 3 * j + a));
  // A capture without one of the markers is refused, naming it and the marker.
  std::vector<InputStatistics> odd = in;
  odd[2].markers[4] = "elsewhere";
  CHECK_THROWS_WITH_AS(pool_inputs(odd), doctest::Contains("'take2'"), invalid_input);
  CHECK_THROWS_WITH_AS(pool_inputs(odd), doctest::Contains("no marker 'm4'"), invalid_input);
  CHECK_THROWS_AS(pool_inputs({}), invalid_input);
}

TEST_CASE("prepare_by_input: one block per capture - each fold's training data is the other captures") {
  const std::vector<InputStatistics> in = three_inputs();
  const EvaluationData d = prepare_by_input(pool_inputs(in));
  CHECK(d.protocol.folds == 3);
  CHECK(d.fold_begin == std::vector<Index>{0, 24, 49, 75});
  CHECK(d.inputs == std::vector<std::string>{"take0", "take1", "take2"});
  // Displacements are each capture's own, to rounding of (rest + d) - rest.
  for (Index c = 0; c < 3; ++c)
    CHECK((d.displacement.middleRows(d.fold_begin[std::size_t(c)], in[std::size_t(c)].frame_count()) -
           in[std::size_t(c)].displacement)
              .cwiseAbs()
              .maxCoeff() < 1e-9);
  const EvaluationData t = training_data(d, 1);
  CHECK(t.inputs == std::vector<std::string>{"take0", "take2"});
  CHECK(t.input_begin == std::vector<Index>{0, 24, 50});
  CHECK(t.fold_begin == t.input_begin);
  // Fewer than 3 captures cannot be held out one at a time.
  CHECK_THROWS_WITH_AS(prepare_by_input(pool_inputs({in[0], in[1]})), doctest::Contains("evaluate.by_input"),
                       invalid_input);
}

TEST_CASE("by input: the nested error per capture is the definition's - the layout chosen without it") {
  const std::vector<InputStatistics> in = three_inputs();
  const EvaluationData d = prepare_by_input(pool_inputs(in));
  const MethodComparison cmp(d, true);
  const std::vector<MethodRow> rows = cmp.run(QrMethod(), {3});
  REQUIRE(rows.size() == 1);
  const MethodRow& r = rows.front();
  double sse = 0;
  for (Index c = 0; c < 3; ++c) {
    // The layout of fold c is QR's on the other captures alone.
    const EvaluationData t = training_data(d, c);
    CHECK(r.nested_layouts[std::size_t(c)] == QrMethod().choose(t, 3, {}).selected);
    const double block = eval_support::definition_block_sse(d, r.nested_layouts[std::size_t(c)], c, {c});
    const double n = double(d.fold_begin[std::size_t(c + 1)] - d.fold_begin[std::size_t(c)]);
    CHECK(r.nested_block_rmse[std::size_t(c)] == doctest::Approx(std::sqrt(block / (n * double(d.marker_count())))));
    sse += block;
  }
  CHECK(r.nested_rmse == doctest::Approx(std::sqrt(sse / double(d.frame_count() * d.marker_count()))));
}

TEST_CASE("by input: the rows from choices made apart are the rows of run") {
  // What the archive's tasks do (choose_on per choice, then rows) against run().
  const EvaluationData d = prepare_by_input(pool_inputs(three_inputs()));
  const MethodComparison cmp(d, true);
  const auto method = make_method("variance");
  const std::vector<Index> counts{2, 4};
  std::vector<std::vector<ClusteredLayout>> chosen;
  for (Index t = cmp.choices() - 1; t >= 0; --t) chosen.insert(chosen.begin(), cmp.choose_on(*method, t, counts));
  const std::vector<MethodRow> apart = cmp.rows(*method, counts, chosen), whole = cmp.run(*method, counts);
  for (std::size_t i = 0; i < counts.size(); ++i) {
    CHECK(apart[i].layout.selected == whole[i].layout.selected);
    CHECK(apart[i].nested_rmse == whole[i].nested_rmse);  // bit for bit
    CHECK(apart[i].nested_block_rmse == whole[i].nested_block_rmse);
    CHECK(apart[i].linear.overall.rmse_mm == whole[i].linear.overall.rmse_mm);
  }
  CHECK_THROWS_AS(cmp.choose_on(*method, cmp.choices(), counts), invalid_input);
  CHECK_THROWS_AS(cmp.rows(*method, counts, {}), invalid_input);
}

TEST_CASE("low_rank: the best rank-r approximation as two factors - the variance it keeps - exact at full rank") {
  const InputStatistics s = three_inputs(30, 12).front();  // 30 frames, 15 markers (45 columns)
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(s.displacement, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  for (Index r : {1, 4, 9}) {
    const InputStatistics l = low_rank(s, r);
    REQUIRE(l.rank() == r);
    CHECK(l.displacement.rows() == 30);
    CHECK(l.displacement.cols() == r);
    CHECK(l.basis.cols() == 45);
    // Eckart-Young: the SVD truncated to r, by its definition.
    const Eigen::MatrixXd best =
        svd.matrixU().leftCols(r) * sv.head(r).asDiagonal() * svd.matrixV().leftCols(r).transpose();
    CHECK((l.full_displacement() - best).norm() <= 1e-8 * s.displacement.norm());
    CHECK(l.variance_kept == doctest::Approx(sv.head(r).squaredNorm() / sv.squaredNorm()));
    CHECK(l.variance_kept < 1.0);
    // Its bytes round-trip, and the pooled rows are the product.
    const InputStatistics back = InputStatistics::deserialize(l.serialize());
    CHECK(back.serialize() == l.serialize());
    CHECK(back.variance_kept == l.variance_kept);
    const PooledInputs p = pool_inputs({l, l, l});
    CHECK((p.capture.positions.topRows(30).rowwise() - p.capture.positions.row(0)).norm() > 0);
  }
  // Ranks at least the frames keep the displacements exactly, with no basis.
  const InputStatistics same = low_rank(s, 30);
  CHECK(same.rank() == -1);
  CHECK(same.serialize() == s.serialize());
  CHECK_THROWS_AS(low_rank(s, 0), invalid_input);
  CHECK_THROWS_AS(low_rank(low_rank(s, 3), 2), invalid_input);
}
