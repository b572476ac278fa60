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

/// `s` with its markers listed in the order `order` (order[j] = the old index of new marker j):
/// what another export of the same take gives, columns permuted.
InputStatistics permuted(const InputStatistics& s, const std::vector<Index>& order) {
  InputStatistics p = s;
  for (std::size_t j = 0; j < order.size(); ++j) {
    const Index o = order[j];
    p.markers[j] = s.markers[std::size_t(o)];
    p.region[j] = s.region[std::size_t(o)];
    p.rest.row(Index(j)) = s.rest.row(o);
    for (Index a = 0; a < 3; ++a) p.displacement.col(3 * Index(j) + a) = s.displacement.col(3 * o + a);
  }
  return p;
}

/// A reversed order of m markers, and a rotation by 2: two permutations that move every marker.
std::vector<Index> reversed(Index m) {
  std::vector<Index> o;
  for (Index j = m - 1; j >= 0; --j) o.push_back(j);
  return o;
}
std::vector<Index> rotated(Index m) {
  std::vector<Index> o;
  for (Index j = 0; j < m; ++j) o.push_back((j + 2) % m);
  return o;
}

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
  // A marker missing from a capture is refused, naming each marker and the capture it is missing from.
  std::vector<InputStatistics> odd = in;
  odd[2].markers[4] = "elsewhere";
  CHECK_THROWS_WITH_AS(pool_inputs(odd), doctest::Contains("optimark.archive.markers"), invalid_input);
  CHECK_THROWS_WITH_AS(pool_inputs(odd), doctest::Contains("'m4' is missing from 'take2'"), invalid_input);
  CHECK_THROWS_WITH_AS(pool_inputs(odd), doctest::Contains("'elsewhere' is missing from 'take0'"), invalid_input);
  CHECK_THROWS_WITH_AS(pool_inputs(odd), doctest::Contains("'elsewhere' is missing from 'take1'"), invalid_input);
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
  // One capture cannot be held out against another.
  CHECK_THROWS_WITH_AS(prepare_by_input(pool_inputs({in[0]})), doctest::Contains("evaluate.by_input"), invalid_input);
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

TEST_CASE("pool_inputs matches markers by name: permuted columns pool to the same capture, bit for bit") {
  const std::vector<InputStatistics> in = three_inputs();
  const Index m = in[0].marker_count();
  const PooledInputs plain = pool_inputs(in);
  // The first capture as it was, the others permuted: the same pooled capture, bit for bit.
  const PooledInputs mixed = pool_inputs({in[0], permuted(in[1], reversed(m)), permuted(in[2], rotated(m))});
  CHECK(mixed.capture.marker_names == plain.capture.marker_names);
  CHECK(mixed.capture.positions == plain.capture.positions);
  CHECK(mixed.input_begin == plain.input_begin);
  REQUIRE(mixed.regions.regions.size() == plain.regions.regions.size());
  CHECK(mixed.regions.regions[0].markers == plain.regions.regions[0].markers);
  // The first permuted too: the first capture's order is the canonical one, and every column
  // is the unpermuted pool's column of that name, bit for bit.
  const PooledInputs all = pool_inputs({permuted(in[0], rotated(m)), permuted(in[1], reversed(m)), in[2]});
  const NameIndex at(plain.capture.marker_names);
  REQUIRE(all.capture.markers() == m);
  for (Index j = 0; j < m; ++j) {
    CHECK(all.capture.marker_names[std::size_t(j)] == in[0].markers[std::size_t((j + 2) % m)]);
    const Index o = at.find(all.capture.marker_names[std::size_t(j)]);
    for (Index a = 0; a < 3; ++a) CHECK(all.capture.positions.col(3 * j + a) == plain.capture.positions.col(3 * o + a));
  }
  // The nested QR layouts, by name, are the same whatever the columns' order (up to ties).
  const EvaluationData d0 = prepare_by_input(plain), d1 = prepare_by_input(mixed);
  const MethodComparison c0(d0, true), c1(d1, true);
  const MethodRow r0 = c0.run(QrMethod(), {3}).front(), r1 = c1.run(QrMethod(), {3}).front();
  CHECK(r0.nested_rmse == r1.nested_rmse);
  CHECK(r0.nested_layouts == r1.nested_layouts);
}

TEST_CASE("pool_inputs: regions by name in every capture - --common-markers pools on the shared markers") {
  std::vector<InputStatistics> in = three_inputs();
  const Index m = in[0].marker_count();
  // Two regions, listed in another order by the third capture: the same regions by name.
  for (InputStatistics& s : in) {
    s.regions = {"upper", "lower"};
    for (Index j = 0; j < m; ++j) s.region[std::size_t(j)] = j < m / 2 ? 0 : 1;
  }
  in[2].regions = {"lower", "upper"};
  for (Index j = 0; j < m; ++j) in[2].region[std::size_t(j)] = j < m / 2 ? 1 : 0;
  const PooledInputs p = pool_inputs(in);
  REQUIRE(p.regions.regions.size() == 2);
  CHECK(p.regions.regions[0].name == "upper");
  CHECK(Index(p.regions.regions[0].markers.size()) == m / 2);
  // A marker in another region in one capture is refused, naming both.
  std::vector<InputStatistics> moved = in;
  moved[1].region[0] = 1;
  CHECK_THROWS_WITH_AS(pool_inputs(moved), doctest::Contains("optimark.archive.regions"), invalid_input);
  CHECK_THROWS_WITH_AS(pool_inputs(moved), doctest::Contains("'m0' is in region 'upper' in 'take0' but in region 'lower' in 'take1'"),
                       invalid_input);
  // An extra marker in one capture, one missing from another.
  std::vector<InputStatistics> odd = three_inputs();
  odd[1].markers[3] = "extra";
  CHECK_THROWS_WITH_AS(pool_inputs(odd), doctest::Contains("'m3' is missing from 'take1'"), invalid_input);
  PoolOptions common;
  common.common_markers = true;
  const PooledInputs shared = pool_inputs(odd, common);
  CHECK(shared.capture.markers() == m - 1);
  CHECK(std::find(shared.capture.marker_names.begin(), shared.capture.marker_names.end(), "m3") ==
        shared.capture.marker_names.end());
  CHECK(shared.dropped[0] == std::vector<std::string>{"m3"});
  CHECK(shared.dropped[1] == std::vector<std::string>{"extra"});
  CHECK(shared.dropped[2] == std::vector<std::string>{"m3"});
  // The shared markers' columns are the captures' own, the first's rest pose plus displacements.
  const Index j4 = 3;  // m4, after m3 was left out
  REQUIRE(shared.capture.marker_names[std::size_t(j4)] == "m4");
  for (Index i = 0; i < odd[1].frame_count(); ++i)
    CHECK(shared.capture.positions(shared.input_begin[1] + i, 3 * j4) == odd[0].rest(4, 0) + odd[1].displacement(i, 12));
  // Nothing in common is refused even so.
  std::vector<InputStatistics> apart = {odd[0], odd[1]};
  for (auto& name : apart[1].markers) name += "_other";
  CHECK_THROWS_WITH_AS(pool_inputs(apart, common), doctest::Contains("no evaluated marker is in every one"), invalid_input);
}

TEST_CASE("by input from two captures: each held out once, the layout chosen on the other, temporal inner blocks") {
  const std::vector<InputStatistics> all = three_inputs(30);
  const std::vector<InputStatistics> in = {all[0], all[1]};
  const EvaluationData d = prepare_by_input(pool_inputs(in));
  CHECK(d.protocol.folds == 2);
  CHECK(d.fold_begin == std::vector<Index>{0, 30, 61});
  for (Index c = 0; c < 2; ++c) {
    // The training data is the other capture alone, cut into 5 contiguous blocks.
    const EvaluationData t = training_data(d, c);
    const Index n = c == 0 ? 31 : 30;
    REQUIRE(t.frame_count() == n);
    CHECK(t.inputs == std::vector<std::string>{c == 0 ? "take1" : "take0"});
    CHECK(t.protocol.folds == single_capture_inner_folds);
    std::vector<Index> want;
    for (Index b = 0; b <= 5; ++b) want.push_back(b * n / 5);
    CHECK(t.fold_begin == want);
  }
  // Every method runs nested on it, optimized and greedy (which cross-validate inside) included;
  // QR's held-out error per capture is the definition's, its layout chosen on the other capture.
  const MethodComparison cmp(d, true);
  const MethodRow r = cmp.run(QrMethod(), {3}).front();
  double sse = 0;
  for (Index c = 0; c < 2; ++c) {
    CHECK(r.nested_layouts[std::size_t(c)] == QrMethod().choose(training_data(d, c), 3, {}).selected);
    const double block = eval_support::definition_block_sse(d, r.nested_layouts[std::size_t(c)], c, {c});
    const double n = double(d.fold_begin[std::size_t(c + 1)] - d.fold_begin[std::size_t(c)]);
    CHECK(r.nested_block_rmse[std::size_t(c)] == doctest::Approx(std::sqrt(block / (n * double(d.marker_count())))));
    sse += block;
  }
  CHECK(r.nested_rmse == doctest::Approx(std::sqrt(sse / double(d.frame_count() * d.marker_count()))));
  MethodSettings settings;
  for (const char* name : {"optimized", "greedy", "variance"}) {
    CAPTURE(name);
    const MethodRow row = cmp.run(*make_method(name, settings), {3}).front();
    CHECK(row.nested_block_rmse.size() == 2);
    CHECK(row.nested_rmse > 0);
  }
  // A temporal 2-block nested evaluation of one capture stays refused (its training data would
  // be one block).
  EvaluationProtocol two;
  two.folds = 2;
  const Capture one = eval_support::combination_capture(30, 5, 11, 0.05);
  const EvaluationData t2 = prepare_evaluation(one, RegionMap::single(one), two);
  CHECK_THROWS_WITH_AS(training_data(t2, 0), doctest::Contains("evaluate.nested"), invalid_input);
}
