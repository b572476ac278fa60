// The two forms of the evaluation data (eval/protocol.hpp "Two forms"): frame space against
// the dense form on the same captures, on both sides of the automatic threshold, and frame
// space's pieces against their definitions.
#include <doctest/doctest.h>

#include <Eigen/SVD>
#include <optimark/compare.hpp>
#include <optimark/eval.hpp>
#include <optimark/select.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "eval/eval_support.hpp"

using namespace optimark;

namespace {
EvaluationData prepared(const Capture& c, const RegionMap& regions, EvaluationForm form, Index stride = 1,
                        Index limit = 2048) {
  EvaluationProtocol p;
  p.stride = stride;
  p.form = form;
  p.dense_marker_limit = limit;
  return prepare_evaluation(c, regions, p);
}
RegionMap one_region(const Capture& c) {
  RegionMap map;
  map.regions.push_back(Region{"all", c.marker_names});
  return map;
}
}  // namespace

TEST_SUITE("eval") {
  TEST_CASE("frame space: the automatic form by size - and nothing of size M x M") {
    const Capture c = synthesize_dense(60, 40, 3);
    const EvaluationData small = prepared(c, one_region(c), EvaluationForm::automatic);
    CHECK_FALSE(small.frame_space);
    CHECK(small.similarity.rows() == 60);
    // 60 markers above a limit of 50 and 40 frames < 180 coordinates: frame space.
    const EvaluationData large = prepared(c, one_region(c), EvaluationForm::automatic, 1, 50);
    CHECK(large.frame_space);
    CHECK(large.similarity.size() == 0);
    CHECK(large.frame_gram.rows() == 40);
    CHECK(large.column_scale.size() == 180);
    // Many frames: N >= 3M keeps the dense form whatever the limit.
    const Capture tall = synthesize_dense(10, 40, 3);
    CHECK_FALSE(prepared(tall, one_region(tall), EvaluationForm::automatic, 1, 5).frame_space);
  }

  TEST_CASE("frame space: similarity columns - blocks and region means equal the dense matrix") {
    SynthCapture s = synthesize_face();
    // A constant marker: the zero-variance rule (0 off the diagonal, 3 on it).
    for (Index t = 0; t < s.capture.frames(); ++t)
      for (Index a = 0; a < 3; ++a) s.capture.positions(t, 3 * 5 + a) = 7.0 + double(a);
    const EvaluationData dense = prepared(s.capture, s.regions, EvaluationForm::dense, 50);
    const EvaluationData frame = prepared(s.capture, s.regions, EvaluationForm::frame_space, 50);
    REQUIRE(frame.frame_space);
    const Index five = frame.find(s.capture.marker_names[5]);
    const std::vector<Index> cols = {0, five, 17, 40, frame.marker_count() - 1};
    const Eigen::MatrixXd a = similarity_columns(dense, cols), b = similarity_columns(frame, cols);
    CHECK((a - b).cwiseAbs().maxCoeff() < 1e-11);
    CHECK(b(five, 1) == 3.0);
    CHECK(b(0, 1) == 0.0);
    const std::vector<Index> rows = {3, five, 9, 77};
    CHECK((similarity_block(dense, rows, cols) - similarity_block(frame, rows, cols)).cwiseAbs().maxCoeff() < 1e-11);
    std::vector<Index> region0;
    for (Index j = 0; j < frame.marker_count(); ++j)
      if (frame.region[std::size_t(j)] == 0) region0.push_back(j);
    CHECK(mean_similarity(frame, region0) == doctest::Approx(mean_similarity(dense, region0)).epsilon(1e-12));
    CHECK(assign_by_correlation(frame, cols) == assign_by_correlation(dense, cols));
    // A fold's training data keeps the form, its Gram the block of the whole one.
    const EvaluationData t = training_data(frame, 2), td = training_data(dense, 2);
    CHECK(t.frame_space);
    CHECK((t.frame_gram - t.displacement * t.displacement.transpose()).cwiseAbs().maxCoeff() <
          1e-9 * t.frame_gram.cwiseAbs().maxCoeff());
    CHECK((similarity_columns(t, cols) - similarity_columns(td, cols)).cwiseAbs().maxCoeff() < 1e-11);
  }

  TEST_CASE("frame space: the held-out error of a block equals the definition and the dense Grams") {
    const Capture c = eval_support::combination_capture(90, 20, 5, 0.3);
    const EvaluationData dense = prepared(c, one_region(c), EvaluationForm::dense);
    const EvaluationData frame = prepared(c, one_region(c), EvaluationForm::frame_space);
    const FoldErrors fd(dense), ff(frame);
    REQUIRE(ff.blocks() == 5);
    CHECK(ff.total_count() == 90);
    for (const std::vector<Index>& sel : {std::vector<Index>{0}, {4, 1}, {0, 1, 2, 9, 14}})
      for (std::size_t b = 0; b < ff.blocks(); ++b) {
        const double truth = eval_support::definition_block_sse(frame, sel, Index(b), {Index(b)});
        CHECK(ff.sse(sel, b) == doctest::Approx(truth).epsilon(1e-9));
        CHECK(fd.sse(sel, b) == doctest::Approx(truth).epsilon(1e-9));
      }
  }

  TEST_CASE("frame space: the linear report in kernel form equals the fitted map's - every statistic - per region") {
    SynthCapture s = synthesize_face();
    const EvaluationData dense = prepared(s.capture, s.regions, EvaluationForm::dense, 50);
    const EvaluationData frame = prepared(s.capture, s.regions, EvaluationForm::frame_space, 50);
    // 3 and 24 markers: fewer and more coordinates than a block's training frames.
    for (const std::vector<Index>& sel : {std::vector<Index>{4, 40, 90}, [] {
           std::vector<Index> v;
           for (Index j = 0; j < 24; ++j) v.push_back(5 * j);
           return v;
         }()}) {
      CAPTURE(sel.size());
      const ReconstructionReport a = evaluate_linear(dense, sel), b = evaluate_linear(frame, sel);
      REQUIRE(a.per_region.size() == b.per_region.size());
      const auto same = [](const ErrorStats& x, const ErrorStats& y) {
        CHECK(y.samples == x.samples);
        CHECK(y.rmse_mm == doctest::Approx(x.rmse_mm).epsilon(1e-9));
        CHECK(y.mean_mm == doctest::Approx(x.mean_mm).epsilon(1e-9));
        CHECK(y.p95_mm == doctest::Approx(x.p95_mm).epsilon(1e-9));
        CHECK(y.max_mm == doctest::Approx(x.max_mm).epsilon(1e-9));
      };
      same(a.overall, b.overall);
      for (std::size_t r = 0; r < a.per_region.size(); ++r) same(a.per_region[r], b.per_region[r]);
    }
  }

  TEST_CASE("frame space: greedy's kernel-form criterion equals the definition and the dense Grams - every extension") {
    // Layouts of fewer coordinates than training frames (a singular kernel), more of them
    // (beyond the frames' rank), with pairs (six-column units); both sides of the threshold.
    for (const auto& shape : {std::tuple<Index, Index, std::uint64_t>{40, 30, 1}, {30, 120, 2}}) {
      const Capture c = synthesize_dense(std::get<0>(shape), std::get<1>(shape), std::get<2>(shape));
      CAPTURE(std::get<1>(shape));
      const EvaluationData dense = prepared(c, one_region(c), EvaluationForm::dense);
      const EvaluationData frame = prepared(c, one_region(c), EvaluationForm::frame_space);
      const GramCvCriterion cd(fold_grams(dense));
      const FrameCvCriterion cf(frame);
      const FoldErrors errors(frame);
      const double scale = errors.cv_sse({0});  // the error of a one-marker layout
      for (const std::vector<Index>& sel : {std::vector<Index>{}, {5}, {0, 7, 3, 12}, {1, 2, 4, 6, 8, 9, 10, 11, 13, 14}}) {
        CAPTURE(sel.size());
        std::vector<std::vector<Index>> units = {{15, 16}, {29}};
        for (Index j = 17; j < 29; ++j) units.push_back({j});
        const std::vector<double> a = cd.sse_extended(sel, units), b = cf.sse_extended(sel, units);
        REQUIRE(b.size() == units.size());
        for (std::size_t u = 0; u < units.size(); ++u) {
          std::vector<Index> ext = sel;
          ext.insert(ext.end(), units[u].begin(), units[u].end());
          const double truth = errors.cv_sse(ext);
          CHECK(b[u] == doctest::Approx(truth).epsilon(1e-7));
          // The dense criterion's rounding where C_AA is nearly singular at the ridge
          // (greedy.hpp): on these low-rank captures up to 1e-3 of a small error, so it is
          // held to a fraction of a one-marker layout's error.
          CHECK(std::abs(a[u] - truth) <= 1e-5 * scale);
        }
      }
    }
    EvaluationProtocol none;
    none.ridge = 0;
    none.stride = 1;
    none.form = EvaluationForm::frame_space;
    const Capture c = synthesize_dense(30, 40, 3);
    const EvaluationData d = prepare_evaluation(c, one_region(c), none);
    CHECK_THROWS_WITH_AS(FrameCvCriterion{d}, doctest::Contains("[optimark.evaluate.ridge]"), invalid_input);
    const EvaluationData ok = prepared(c, one_region(c), EvaluationForm::frame_space);
    CHECK_THROWS_WITH_AS(FrameCvCriterion(ok).sse_extended({0}, {{1, 2, 3}}), doctest::Contains("[optimark.select.units]"),
                         invalid_input);
  }

  TEST_CASE("frame space: greedy chooses as in the dense form - plain and nested - with pairs and regions") {
    SynthCapture s = synthesize_face();
    const EvaluationData dense = prepared(s.capture, s.regions, EvaluationForm::dense, 50);
    const EvaluationData frame = prepared(s.capture, s.regions, EvaluationForm::frame_space, 50);
    GreedyOptions o;
    o.pairs = {{20, 30}, {21, 31}, {2, 5}};
    o.symmetric = true;
    GreedySelector gd(dense, o), gf(frame, o);
    for (Index k : {1, 6, 15}) {
      CAPTURE(k);
      const GreedyResult a = gd.select(k), b = gf.select(k);
      CHECK(a.markers == b.markers);
      REQUIRE(a.cv_rmse.size() == b.cv_rmse.size());
      for (std::size_t i = 0; i < a.cv_rmse.size(); ++i) CHECK(b.cv_rmse[i] == doctest::Approx(a.cv_rmse[i]).epsilon(1e-7));
    }
    const NestedGreedyResult nd = nested_greedy(dense, 8, o), nf = nested_greedy(frame, 8, o);
    CHECK(nd.layouts == nf.layouts);
    CHECK(nf.rmse == doctest::Approx(nd.rmse).epsilon(1e-9));
  }

  TEST_CASE("frame space: the conditional-variance optimiser: objective and layouts as in the dense form") {
    // Both sides of the automatic threshold: each capture run in both forms.
    for (const auto& shape : {std::tuple<Index, Index, std::uint64_t>{40, 30, 1}, {150, 40, 2}, {120, 400, 4}}) {
      const Index markers = std::get<0>(shape);
      CAPTURE(markers);
      const Capture c = synthesize_dense(markers, std::get<1>(shape), std::get<2>(shape));
      const EvaluationData dense = prepared(c, one_region(c), EvaluationForm::dense);
      const EvaluationData frame = prepared(c, one_region(c), EvaluationForm::frame_space);
      const ConditionalVarianceSelector sd(dense), sf(frame);
      CHECK(sf.frame_space());
      const std::vector<Index> some = {0, 7, 3};
      CHECK(sf.objective(some) == doctest::Approx(sd.objective(some)).epsilon(1e-10));
      for (Index k : {1, 5, 12}) {
        CAPTURE(k);
        const OptimizedLayout a = sd.select(k), b = sf.select(k);
        CHECK(a.markers == b.markers);
        CHECK(a.exchanges == b.exchanges);
        CHECK(b.objective_mm2 == doctest::Approx(a.objective_mm2).epsilon(1e-9));
        CHECK(b.greedy_objective_mm2 == doctest::Approx(a.greedy_objective_mm2).epsilon(1e-9));
      }
    }
  }

  TEST_CASE("frame space: constraints and pairs choose as in the dense form") {
    SynthCapture s = synthesize_face();
    const EvaluationData dense = prepared(s.capture, s.regions, EvaluationForm::dense, 50);
    const EvaluationData frame = prepared(s.capture, s.regions, EvaluationForm::frame_space, 50);
    SelectionConstraints con;
    con.fixed = {3};
    con.forbidden = {10, 11, 12};
    con.pairs = {{20, 30}, {21, 31}};
    con.symmetric = true;
    const ConditionalVarianceSelector sd(dense, con), sf(frame, con);
    for (Index k : {6, 15}) CHECK(sd.select(k).markers == sf.select(k).markers);
  }

  TEST_CASE("frame space: every method of the registry chooses as in the dense form - plain and nested") {
    SynthCapture s = synthesize_face();
    const EvaluationData dense = prepared(s.capture, s.regions, EvaluationForm::dense, 50);
    const EvaluationData frame = prepared(s.capture, s.regions, EvaluationForm::frame_space, 50);
    MethodSettings settings;
    settings.capture = &s.capture;
    settings.regions = s.regions;
    const std::vector<Index> counts = {6, 10};
    const MethodComparison cd(dense, true), cf(frame, true);
    for (const std::string& name : {"seed", "random", "farthest", "qr", "greedy", "variance", "optimized"}) {
      CAPTURE(name);
      const auto method = make_method(name, settings);
      const std::vector<MethodRow> a = cd.run(*method, counts), b = cf.run(*method, counts);
      for (std::size_t i = 0; i < counts.size(); ++i) {
        CHECK(a[i].layout.selected == b[i].layout.selected);
        CHECK(a[i].layout.owner == b[i].layout.owner);
        CHECK(a[i].nested_layouts == b[i].nested_layouts);
        CHECK(b[i].nested_rmse == doctest::Approx(a[i].nested_rmse).epsilon(1e-9));
        CHECK(b[i].linear.overall.rmse_mm == doctest::Approx(a[i].linear.overall.rmse_mm).epsilon(1e-9));
      }
    }
  }

  TEST_CASE("frame space: k-medoids by CLARA is PAM where the sample is every marker - and never costs more than its first sample") {
    const Capture c = synthesize_dense(30, 40, 6);
    const EvaluationData dense = prepared(c, one_region(c), EvaluationForm::dense);
    const EvaluationData frame = prepared(c, one_region(c), EvaluationForm::frame_space);
    // 30 markers < 40 + 2K: the sample is the whole set, so CLARA is PAM on the whole matrix.
    const Eigen::MatrixXd distance = (1.0 - dense.similarity.array() / 3.0).matrix();
    for (Index k : {2, 5}) CHECK(clara_medoids(frame, k) == k_medoids(distance, k).medoids);
    // 300 markers: samples of 50; more samples never cost more (each holds the best medoids).
    const Capture big = synthesize_dense(300, 40, 7);
    const EvaluationData f2 = prepared(big, one_region(big), EvaluationForm::frame_space);
    const auto cost = [&](const std::vector<Index>& med) {
      const Eigen::MatrixXd r = similarity_columns(f2, med);
      double total = 0;
      for (Index j = 0; j < r.rows(); ++j) total += 1 - r.row(j).maxCoeff() / 3;
      return total;
    };
    const std::vector<Index> one = clara_medoids(f2, 5, 1), five = clara_medoids(f2, 5, 5);
    CHECK(cost(five) <= cost(one));
    CHECK(five == clara_medoids(f2, 5, 5));  // deterministic
    CHECK(five.size() == 5);
  }
}

TEST_SUITE("eval") {
  TEST_CASE("frame space: QR pivots by downdated norms equal the residual-updating pivots") {
    const Capture c = synthesize_dense(200, 40, 8);
    const EvaluationData d = prepared(c, one_region(c), EvaluationForm::dense);
    const Eigen::MatrixXd v = Eigen::BDCSVD<Eigen::MatrixXd>(d.displacement, Eigen::ComputeThinV).matrixV();
    for (Index k : {1, 4, 13}) {
      CAPTURE(k);
      const Index r = std::min<Index>(3 * k, v.cols());
      CHECK(qr_pivots_downdated(Eigen::MatrixXd(v.leftCols(r)), k, 3) == qr_pivots(v.leftCols(r).transpose(), k, 3));
      CHECK(qr_markers(d.displacement, k, &v, true) == qr_markers(d.displacement, k, &v, false));
    }
    // The frame-space route to V (QR of the transpose, then the N x N SVD): orthonormal, the same
    // leading singular subspaces as BDCSVD on the wide matrix (their projectors agree where the
    // singular values are apart), and so the same pivots.
    const Eigen::MatrixXd w = wide_right_singular_vectors(d.displacement);
    REQUIRE(w.rows() == v.rows());
    REQUIRE(w.cols() == v.cols());
    CHECK((w.transpose() * w - Eigen::MatrixXd::Identity(w.cols(), w.cols())).norm() < 1e-10);
    const Eigen::VectorXd sigma = Eigen::BDCSVD<Eigen::MatrixXd>(d.displacement).singularValues();
    for (Index r : {1, 3, 12}) {
      CAPTURE(r);
      REQUIRE(sigma(r - 1) > 1.01 * sigma(r));
      CHECK((w.leftCols(r) * w.leftCols(r).transpose() - v.leftCols(r) * v.leftCols(r).transpose()).norm() < 1e-8);
    }
    for (Index k : {1, 4, 13}) CHECK(qr_markers(d.displacement, k, &w, true) == qr_markers(d.displacement, k, &v, true));
    CHECK_THROWS_AS(wide_right_singular_vectors(Eigen::MatrixXd::Ones(5, 3)), invalid_input);
    // A repeated block: once one copy is chosen the other's residual is zero, so it comes last.
    Eigen::MatrixXd a = Eigen::MatrixXd::Random(30, 20);
    a.middleRows(3, 3) = a.topRows(3);
    const std::vector<Index> p = qr_pivots_downdated(a, 6, 3);
    CHECK(p == qr_pivots(a.transpose(), 6, 3));
    CHECK(std::count(p.begin(), p.end(), 0) + std::count(p.begin(), p.end(), 1) == 1);
  }
}
