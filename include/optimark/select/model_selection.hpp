// The recommendation: choose among candidate methods by inner cross-validation.
//
// No single criterion wins on every capture (docs/evaluation.md: QR on the concatenated
// AnimFace takes, k-medoids on the built-in capture, the conditional-variance optimiser on
// others), and a user cannot know in advance which to trust. InnerCvSelection asks the data:
// given training frames T with blocks 1..F (one per capture when T pools at least 3 captures,
// eval/by_input.hpp, so that the choice is judged on captures it has not seen; else T cut into
// `inner_folds` contiguous blocks) and a K,
//   1. for every candidate method c and every block b of T, c chooses K markers on T without
//      b (training_data(T, b)), the linear map is fitted on T's other blocks and tested on b
//      (linear_fold_sse): the inner nested RMSE of c, e_c = sqrt(sum_b SSE_cb / (N_T M));
//   2. the candidate of least e_c chooses the layout on all of T, where a candidate within
//      `tolerance` (1 %) of the least e_c ties with it and ties go to the earlier candidate
//      (variance, then QR, k-medoids, farthest): inner scores that close are noise, and the
//      turnovers they caused cost up to 4 % held out. Measured on the 31 (capture, K) cells of
//      docs/evaluation.md (24 cells, plus leave-one-take-out at 4 K and the optimised ones),
//      1 % left no cell worse and 6 better than 0 % (e.g. leave-one-take-out K = 10: 2.699 ->
//      2.616 mm); 2 % made 3 worse. With SelectionConstraints::one_per_region, the
//      best-ranked candidate whose layout has a marker in every region (when K allows; the
//      first ranked if none has).
// Inside an outer nested evaluation T is the outer fold's training frames, so the outer test
// block takes no part in either step: the selection is as honest as any single method's.
// The result is therefore the best candidate as far as the training frames can tell, not a
// guaranteed minimum: the outer error can still exceed the best candidate's when the inner
// ranking of two close candidates turns over on the test block.
//
// Cost: for every K, F inner choices per candidate, and one on all of T for the candidate
// taken (and for those passed over by the region rule); choose_all() runs each candidate's
// inner chooser for every K of a request before building the next, so the memory held is one
// candidate's on one inner training set at a time per thread. With `threads` > 1 the inner
// blocks run on several threads (parallel.hpp; each block's errors are summed in block order
// afterwards, so the layouts and numbers are the same for any count).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../support/parallel.hpp"
#include "../types.hpp"
#include "../eval/fold_error.hpp"
#include "../eval/gram_cv.hpp"
#include "method.hpp"
#include "../eval/nested.hpp"
#include "../eval/protocol.hpp"
#include "../eval/statistics.hpp"

namespace optimark {

class InnerCvSelection : public PreparedMethod {
 public:
  /// `inner_folds`: the contiguous blocks the training frames are cut into for the inner
  /// cross-validation (>= 3); training data of at least 3 pooled captures (eval/by_input.hpp)
  /// holds out one capture at a time instead. default = 5.
  /// `threads`: for the inner blocks (see the top). default = 1.
  /// `tolerance`: a candidate whose inner RMSE is within this fraction of the least counts as
  /// tied with it, and ties go to the earlier candidate (see the top). default = 0.01.
  explicit InnerCvSelection(std::vector<std::shared_ptr<const LayoutMethod>> candidates,
                            std::string name = "optimized", Index inner_folds = 5, int threads = 1,
                            double tolerance = 0.01)
      : candidates_(std::move(candidates)),
        name_(std::move(name)),
        inner_folds_(inner_folds),
        threads_(threads),
        tolerance_(tolerance) {
    if (!(tolerance_ >= 0) || !std::isfinite(tolerance_))
      throw invalid_input("select.tolerance", "the inner cross-validation's tie tolerance must be a finite number >= 0");
    if (inner_folds_ < 3)
      throw invalid_input("select.inner_folds", "inner cross-validation needs at least 3 blocks, got " +
                                                    std::to_string(inner_folds_));
    if (candidates_.empty()) throw invalid_input("select.candidates", "inner cross-validation needs a candidate method");
    for (const auto& c : candidates_)
      if (!c) throw invalid_input("select.candidates", "a candidate method is null");
  }

  std::string name() const override { return name_; }
  bool honours_constraints() const override {
    for (const auto& c : candidates_)
      if (c->honours_constraints()) return true;
    return false;
  }
  const std::vector<std::shared_ptr<const LayoutMethod>>& candidates() const { return candidates_; }

  std::unique_ptr<LayoutChooser> prepare(const EvaluationData& training,
                                         const SelectionConstraints& constraints) const override {
    if (training.inputs.size() < 3 && training.frame_count() < 2 * inner_folds_)
      throw invalid_input("select.inner_folds",
                          "method '" + name_ + "' cuts its training frames into " + std::to_string(inner_folds_) +
                              " blocks for its inner cross-validation and needs at least 2 frames per block, got " +
                              std::to_string(training.frame_count()) + " frames");
    std::vector<const LayoutMethod*> eligible;
    for (const auto& c : candidates_)
      if (!constraints.restricts() || c->honours_constraints()) eligible.push_back(c.get());
    if (eligible.empty()) check_constraints(*this, constraints);  // no candidate honours them
    return std::make_unique<Chooser>(training, constraints, std::move(eligible), inner_folds_, threads_, tolerance_);
  }

 private:
  struct Chooser : LayoutChooser {
    const EvaluationData& data;
    SelectionConstraints constraints;
    std::vector<const LayoutMethod*> eligible;
    Index inner_folds;
    int threads;
    double tolerance;
    Chooser(const EvaluationData& d, SelectionConstraints c, std::vector<const LayoutMethod*> e, Index f, int t,
            double tol)
        : data(d), constraints(std::move(c)), eligible(std::move(e)), inner_folds(f), threads(t), tolerance(tol) {}

    ClusteredLayout choose(Index k) override { return choose_all({k}).front(); }

    /// Whether `selected` has a marker in every region that has markers, or K is too small for that.
    bool covers_regions(const std::vector<Index>& selected, Index k) const {
      std::vector<bool> has(data.regions.size(), false), any(data.regions.size(), false);
      for (Index r : data.region) any[std::size_t(r)] = true;
      for (Index j : selected) has[std::size_t(data.region[std::size_t(j)])] = true;
      Index needed = 0;
      for (bool a : any) needed += a ? 1 : 0;
      if (k < needed) return true;
      for (std::size_t r = 0; r < has.size(); ++r)
        if (any[r] && !has[r]) return false;
      return true;
    }

    std::vector<ClusteredLayout> choose_all(const std::vector<Index>& counts) override {
      // The inner blocks: with at least 3 pooled captures (eval/by_input.hpp), one capture each,
      // so the choice is judged as the outer protocol judges it, on a capture it has not seen;
      // else the training frames cut again into inner_folds contiguous blocks.
      // The boundaries are passed on, not set in a copy of the data: at 100,000 markers x 120
      // frames that copy was 288 MB of the peak.
      const bool by_input = data.inputs.size() >= 3;
      const Index blocks = by_input ? Index(data.inputs.size()) : inner_folds;
      std::vector<Index> cut;
      if (by_input) cut = data.input_begin;
      else
        for (Index b = 0; b <= blocks; ++b) cut.push_back(b * data.frame_count() / blocks);
      const FoldErrors grams(data, cut);
      const double samples = double(grams.total_count() * data.marker_count());
      // block_sse[b][c][i]: candidate c's squared error on inner block b at counts[i]; summed in
      // block order into sse[c][i], its inner nested squared error.
      std::vector<std::vector<std::vector<double>>> block_sse(
          static_cast<std::size_t>(blocks), std::vector<std::vector<double>>(eligible.size(), std::vector<double>(counts.size(), 0.0)));
      // The pieces of work: with threads of their own (not inside another parallel_for) one per
      // (candidate, block), candidates in order, so that the threads stay busy to the end (one
      // per block left 5 blocks on 2 threads a round with one idle: `layout --method optimized`
      // at 100,000 x 120); else one per block, its inner training data made once for all the
      // candidates. Each piece writes its own slots, so the sums below are the same either way.
      // What a piece throws is rethrown afterwards in the serial loop's order (block, then
      // candidate), so the error is the same for any thread count.
      const bool fine = threads > 1 && !detail::in_parallel() && eligible.size() > 1;
      const Index per_block = fine ? Index(eligible.size()) : 1;
      std::vector<std::exception_ptr> failed(static_cast<std::size_t>(blocks) * eligible.size());
      parallel_for(blocks * per_block, threads, [&](Index piece) {
        const Index b = fine ? piece % blocks : piece;
        const std::size_t c0 = fine ? std::size_t(piece / blocks) : 0, c1 = fine ? c0 + 1 : eligible.size();
        const std::size_t slot = std::size_t(b) * eligible.size() + c0;
        try {
          const EvaluationData inner = training_data(data, cut, b);
          for (std::size_t c = c0; c < c1; ++c) {
            const std::vector<ClusteredLayout> layouts = eligible[c]->prepare(inner, constraints)->choose_all(counts);
            for (std::size_t i = 0; i < counts.size(); ++i) {
              check_layout(*eligible[c], inner, counts[i], layouts[i]);
              block_sse[std::size_t(b)][c][i] = grams.sse(layouts[i].selected, std::size_t(b));
            }
          }
        } catch (...) {
          failed[slot] = std::current_exception();
        }
      });
      for (const std::exception_ptr& e : failed)
        if (e) std::rethrow_exception(e);
      std::vector<std::vector<double>> sse(eligible.size(), std::vector<double>(counts.size(), 0.0));
      for (const auto& mine : block_sse)
        for (std::size_t c = 0; c < eligible.size(); ++c)
          for (std::size_t i = 0; i < counts.size(); ++i) sse[c][i] += mine[c][i];
      // Per K the best-ranked candidate whose layout meets the region rule (one_per_region: a marker in every region when K allows; the
      // candidates that honour constraints meet it themselves),
      // chosen on all the training frames only for the candidates looked at (without the region
      // rule, the best-ranked one alone).
      std::vector<std::vector<ClusteredLayout>> full(eligible.size());
      const auto layouts_of = [&](std::size_t c) -> const std::vector<ClusteredLayout>& {
        if (full[c].empty()) full[c] = eligible[c]->prepare(data, constraints)->choose_all(counts);
        return full[c];
      };
      std::vector<std::size_t> best(counts.size(), eligible.size());
      std::vector<ClusteredLayout> out(counts.size());
      std::vector<std::string> skipped(counts.size());  // better ranked, but a region left empty
      for (std::size_t i = 0; i < counts.size(); ++i) {
        std::vector<std::size_t> rank(eligible.size());
        for (std::size_t c = 0; c < rank.size(); ++c) rank[c] = c;
        double least = sse[0][i];
        for (const auto& e : sse) least = std::min(least, e[i]);
        // Within `tolerance` of the least inner RMSE (sse is RMSE squared times the samples).
        const auto near = [&](std::size_t c) { return sse[c][i] <= least * (1 + tolerance) * (1 + tolerance); };
        std::stable_sort(rank.begin(), rank.end(), [&](std::size_t x, std::size_t y) {
          if (near(x) != near(y)) return near(x);
          return near(x) ? x < y : sse[x][i] < sse[y][i];
        });
        for (std::size_t c : rank) {
          if (!constraints.one_per_region || covers_regions(layouts_of(c)[i].selected, counts[i])) {
            best[i] = c;
            break;
          }
          skipped[i] += (skipped[i].empty() ? "" : ", ") + eligible[c]->name();
        }
        if (best[i] == eligible.size()) best[i] = rank.front();  // none can: the best, as the others do
        out[i] = layouts_of(best[i])[i];
      }
      for (std::size_t i = 0; i < counts.size(); ++i) {
        ClusteredLayout& l = out[i];
        std::string note = std::string(by_input ? "inner cross-validation (one capture held out at a time) chose "
                                                : "inner cross-validation chose ") +
                           eligible[best[i]]->name() + " (";
        for (std::size_t c = 0; c < eligible.size(); ++c) {
          const double rmse = std::sqrt(sse[c][i] / samples);
          l.details.emplace_back("inner_rmse_mm_" + eligible[c]->name(), rmse);
          char buf[64];
          std::snprintf(buf, sizeof buf, "%s%s %.3f", c ? ", " : "", eligible[c]->name().c_str(), rmse);
          note += buf;
        }
        l.note = note + " mm)";
        if (!skipped[i].empty()) l.note += "; passed over for leaving a region without a marker: " + skipped[i];
        l.details.emplace_back("chosen_candidate", double(best[i]));
      }
      return out;
    }
  };

  std::vector<std::shared_ptr<const LayoutMethod>> candidates_;
  std::string name_;
  Index inner_folds_;
  int threads_;
  double tolerance_;
};

}  // namespace optimark
