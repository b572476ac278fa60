// parallel.hpp and the work that uses it (MethodComparison::threads, optimized's inner blocks):
// every index run exactly once, the lowest failing index's exception, nested loops serial, and
// the same rows bit for bit whatever the thread count, in both forms of the evaluation data.
#include <doctest/doctest.h>

#include <optimark/compare/comparison.hpp>
#include <optimark/support/parallel.hpp>
#include <optimark/select/registry.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face.hpp>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

using namespace optimark;

namespace {
/// Every field a report prints, compared exactly (== on doubles: bit for bit but for -0.0).
void check_same_rows(const std::vector<MethodRow>& a, const std::vector<MethodRow>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CAPTURE(i);
    CHECK(a[i].layout.selected == b[i].layout.selected);
    CHECK(a[i].layout.owner == b[i].layout.owner);
    CHECK(a[i].layout.note == b[i].layout.note);
    CHECK(a[i].layout.details == b[i].layout.details);
    CHECK(a[i].linear.overall.rmse_mm == b[i].linear.overall.rmse_mm);
    CHECK(a[i].linear.overall.p95_mm == b[i].linear.overall.p95_mm);
    CHECK(a[i].influence.overall.rmse_mm == b[i].influence.overall.rmse_mm);
    CHECK(a[i].nested_rmse == b[i].nested_rmse);
    CHECK(a[i].nested_rmse_influence == b[i].nested_rmse_influence);
    CHECK(a[i].nested_layouts == b[i].nested_layouts);
    CHECK(a[i].nested_block_rmse == b[i].nested_block_rmse);
    CHECK(a[i].rmse_draws == b[i].rmse_draws);
  }
}

EvaluationData prepared(const Capture& c, const RegionMap& regions, EvaluationForm form, Index stride = 1) {
  EvaluationProtocol p;
  p.stride = stride;
  p.form = form;
  return prepare_evaluation(c, regions, p);
}
}  // namespace

TEST_SUITE("compare") {
  TEST_CASE("parallel_for: every index once - on up to the threads asked - and serially when nested") {
    for (int threads : {1, 2, 3, 8}) {
      CAPTURE(threads);
      std::vector<int> hits(37, 0);
      std::atomic<int> nested_threads{0};
      parallel_for(37, threads, [&](Index i) {
        ++hits[std::size_t(i)];
        const std::thread::id outer = std::this_thread::get_id();
        bool same = true;
        parallel_for(4, threads, [&](Index) { same = same && std::this_thread::get_id() == outer; });
        if (!same) ++nested_threads;
      });
      CHECK(hits == std::vector<int>(37, 1));
      CHECK(nested_threads == 0);
    }
    int calls = 0;
    parallel_for(0, 2, [&](Index) { ++calls; });
    parallel_for(-3, 2, [&](Index) { ++calls; });
    CHECK(calls == 0);
  }

  TEST_CASE("parallel_for: the exception of the lowest index that throws - after every index ran") {
    for (int threads : {1, 2, 4}) {
      CAPTURE(threads);
      std::atomic<int> ran{0};
      const auto body = [&](Index i) {
        ++ran;
        if (i == 5 || i == 11) throw std::runtime_error("index " + std::to_string(i));
      };
      CHECK_THROWS_WITH_AS(parallel_for(16, threads, body), "index 5", std::runtime_error);
      // Serially the loop stops at the first throw; on a team every index runs.
      CHECK(ran == (threads == 1 ? 6 : 16));
    }
  }

  TEST_CASE("threads: every method's rows are the same for 1 and 2 threads - nested and in both forms") {
    SynthCapture s = synthesize_face();
    MethodSettings settings;
    settings.capture = &s.capture;
    settings.regions = s.regions;
    const std::vector<Index> counts = {6, 10};
    for (EvaluationForm form : {EvaluationForm::dense, EvaluationForm::frame_space}) {
      const EvaluationData d = prepared(s.capture, s.regions, form, 50);
      MethodComparison one(d, true), two(d, true);
      one.threads = 1;
      two.threads = 2;
      for (const std::string name : {"seed", "farthest", "qr", "variance", "optimized"}) {
        CAPTURE(name);
        MethodSettings one_thread = settings, two_threads = settings;
        two_threads.threads = 2;  // optimized's inner blocks too
        check_same_rows(one.run(*make_method(name, one_thread), counts),
                        two.run(*make_method(name, two_threads), counts));
      }
      std::vector<std::unique_ptr<LayoutMethod>> draws;
      for (std::uint64_t seed = 1; seed <= 4; ++seed) draws.push_back(std::make_unique<RandomMethod>(seed));
      check_same_rows(one.run_draws(draws, counts), two.run_draws(draws, counts));
    }
  }

  TEST_CASE("threads: optimized chosen on its own threads (a piece per candidate and block) is the one of 1 thread - dense form") {
    // Outside a comparison, optimized's inner work is cut finer on 2 threads than on 1
    // (select/model_selection.hpp): the layouts, their notes and the inner scores must not change,
    // with the region rule too.
    SynthCapture s = synthesize_face();
    const EvaluationData d = prepared(s.capture, s.regions, EvaluationForm::dense, 10);
    MethodSettings one, two;
    one.capture = two.capture = &s.capture;
    one.regions = two.regions = s.regions;
    two.threads = 2;
    for (const bool per_region : {false, true}) {
      CAPTURE(per_region);
      SelectionConstraints c;
      c.one_per_region = per_region;
      const std::vector<ClusteredLayout> a = make_method("optimized", one)->prepare(d, c)->choose_all({5, 9, 14});
      const std::vector<ClusteredLayout> b = make_method("optimized", two)->prepare(d, c)->choose_all({5, 9, 14});
      REQUIRE(a.size() == 3);
      REQUIRE(b.size() == 3);
      for (std::size_t i = 0; i < a.size(); ++i) {
        CHECK(a[i].selected == b[i].selected);
        CHECK(a[i].owner == b[i].owner);
        CHECK(a[i].note == b[i].note);
        CHECK(a[i].details == b[i].details);
      }
    }
  }

  TEST_CASE("threads: optimized's layout of a dense mesh is the same for 1 and 2 threads") {
    const Capture c = synthesize_dense(2600, 40, 5);
    const EvaluationData d = prepared(c, RegionMap::single(c), EvaluationForm::automatic);
    REQUIRE(d.frame_space);
    MethodSettings one, two;
    two.threads = 2;
    const std::vector<ClusteredLayout> a = make_method("optimized", one)->prepare(d, {})->choose_all({8, 15});
    const std::vector<ClusteredLayout> b = make_method("optimized", two)->prepare(d, {})->choose_all({8, 15});
    REQUIRE(a.size() == 2);
    for (std::size_t i = 0; i < a.size(); ++i) {
      CHECK(a[i].selected == b[i].selected);
      CHECK(a[i].details == b[i].details);
      CHECK(a[i].note == b[i].note);
    }
  }
}
