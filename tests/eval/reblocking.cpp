// training_data and FoldErrors over blocks given as boundaries (how optimized's inner
// cross-validation cuts its training data again without copying it) against the way they were
// reached before: a copy of the data with those blocks set as its own. Both forms, bit for bit.
#include <doctest/doctest.h>

#include <optimark/eval.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face.hpp>

#include <string>
#include <vector>

using namespace optimark;

TEST_SUITE("eval") {
  TEST_CASE("blocks given as boundaries: training_data and FoldErrors equal a copy with those blocks - both forms") {
    const SynthCapture face = synthesize_face();
    const Capture dense_mesh = synthesize_dense(2600, 40, 5);
    for (const bool frame : {false, true}) {
      CAPTURE(frame);
      EvaluationProtocol p;
      p.stride = frame ? 1 : 10;
      const EvaluationData d = frame ? prepare_evaluation(dense_mesh, RegionMap::single(dense_mesh), p)
                                     : prepare_evaluation(face.capture, face.regions, p);
      REQUIRE(d.frame_space == frame);
      const Index n = d.frame_count();
      const std::vector<Index> cut = {0, n / 4, n / 2, 3 * n / 4, n};  // 4 blocks, d has 5
      EvaluationData copy = d;
      copy.protocol.folds = 4;
      copy.fold_begin = cut;
      const std::vector<Index> layout = {0, 7, 19, 33, 48};
      const FoldErrors given(d, cut), own(copy);
      REQUIRE(given.blocks() == 4);
      CHECK(given.total_count() == own.total_count());
      for (Index b = 0; b < 4; ++b) {
        CAPTURE(b);
        CHECK(given.count(std::size_t(b)) == own.count(std::size_t(b)));
        CHECK(given.sse(layout, std::size_t(b)) == own.sse(layout, std::size_t(b)));
        const EvaluationData a = training_data(d, cut, b), e = training_data(copy, b);
        CHECK(a.protocol.folds == 3);
        CHECK(a.protocol.folds == e.protocol.folds);
        CHECK(a.frames == e.frames);
        CHECK(a.fold_begin == e.fold_begin);
        CHECK(a.displacement == e.displacement);
        CHECK(a.similarity == e.similarity);
        CHECK(a.frame_gram == e.frame_gram);
        CHECK(a.column_mean == e.column_mean);
        CHECK(a.column_scale == e.column_scale);
        CHECK(a.frame_space == e.frame_space);
      }
      // The boundaries must span the frames, and leave at least 3 blocks.
      CHECK_THROWS_AS(training_data(d, std::vector<Index>{0, n / 2, n}, 0), invalid_input);
      CHECK_THROWS_AS(training_data(d, std::vector<Index>{1, n / 4, n / 2, n}, 0), invalid_input);
      CHECK_THROWS_AS(training_data(d, std::vector<Index>{0, n / 4, n / 2, n - 1}, 0), invalid_input);
      CHECK_THROWS_AS(training_data(d, cut, 4), invalid_input);
    }
  }
}
