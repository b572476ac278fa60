// The held-out squared error of the linear map (protocol step 4b) on one block, for any layout,
// in either form of the evaluation data (eval/protocol.hpp "Two forms"):
//   dense        from the per-block Gram matrices [3M, 3M] (gram_cv.hpp linear_fold_sse), as
//                every evaluation did until 0.1: its numbers are unchanged;
//   frame space  from the frame Gram D D^T [N, N] and the layout's own columns, O(N p^2 + p^3 +
//                N^2) per call for p = 3K inputs, whatever the number of markers.
// The frame-space form, for block b with test rows T, training rows R (n_r of them), the layout's
// columns X = D(:, A): with mx the training mean of X, Xc = X_R - mx, Ex = X_T - mx,
// Ai = (Xc^T Xc + lambda I)^-1 (the protocol's relative ridge) and the training mean my of every
// coordinate, the fitted map predicts (y_t - my) by h_t^T Yc, H = Ex Ai Xc^T [n_t, n_r],
// Yc = D_R - my. So the squared error over every coordinate is
//   tr(Gc_TT) - 2 tr(H Gc_RT) + tr(H Gc_RR H^T),
// Gc the frame Gram of the displacements about my: Gc_ij = G_ij - u_i - u_j + |my|^2,
// u_i = d_i . my = mean_{r in R} G_ir. It equals linear_fold_sse to rounding
// (tests/eval/frame_space.cpp).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "gram_cv.hpp"
#include "protocol.hpp"

namespace optimark {

class FoldErrors {
 public:
  /// The blocks of `d` (d.fold_begin), in d's form. `d` must outlive this object in frame space
  /// (its displacements are read per call).
  explicit FoldErrors(const EvaluationData& d) : FoldErrors(d, d.fold_begin) {}
  /// The blocks whose boundaries are `fold_begin` (size = [F + 1], from 0 to d's frames): how
  /// an inner cross-validation cuts its training data again without a copy of it.
  FoldErrors(const EvaluationData& d, const std::vector<Index>& fold_begin) : data_(&d) {
    if (d.frame_space) build_frames(d, fold_begin);
    else grams_ = std::make_shared<const FoldGrams>(fold_grams(d, fold_begin));
    fill_counts();
  }
  /// Dense: over Grams computed elsewhere (e.g. greedy's, shared with its selectors).
  explicit FoldErrors(std::shared_ptr<const FoldGrams> grams) : grams_(std::move(grams)) { fill_counts(); }

  std::size_t blocks() const { return count_.size(); }
  Index count(std::size_t b) const { return count_[b]; }
  Index total_count() const { return total_; }

  /// Squared 3D errors (mm^2) on block b of the linear map on `selected` fitted on the other blocks.
  double sse(const std::vector<Index>& selected, std::size_t b) const {
    if (grams_) return linear_fold_sse(*grams_, selected, b);
    const Fold& f = folds_[b];
    const Eigen::MatrixXd& disp = data_->displacement;
    const Index p = 3 * Index(selected.size()), nr = Index(f.train.size()), nt = Index(f.test.size());
    Eigen::MatrixXd xr(nr, p), xt(nt, p);
    for (std::size_t k = 0; k < selected.size(); ++k)
      for (Index a = 0; a < 3; ++a) {
        const Index c = 3 * selected[k] + a, at = 3 * Index(k) + a;
        for (Index i = 0; i < nr; ++i) xr(i, at) = disp(f.train[std::size_t(i)], c);
        for (Index i = 0; i < nt; ++i) xt(i, at) = disp(f.test[std::size_t(i)], c);
      }
    const Eigen::RowVectorXd mx = xr.colwise().mean();
    xr.rowwise() -= mx;
    xt.rowwise() -= mx;
    Eigen::MatrixXd c = xr.transpose() * xr;
    const double tr = c.trace();
    c.diagonal().array() += ridge_ * (tr > 0 ? tr / double(p) : 1.0);
    const Eigen::MatrixXd h = xt * c.ldlt().solve(xr.transpose());  // [n_t, n_r]
    const double cross = h.cwiseProduct(f.gc_tr).sum();
    const double fit = (h * f.gc_rr).cwiseProduct(h).sum();
    return std::max(f.trace_tt - 2 * cross + fit, 0.0);
  }

  /// Cross-validated sum over every block.
  double cv_sse(const std::vector<Index>& selected) const {
    double s = 0;
    for (std::size_t b = 0; b < blocks(); ++b) s += sse(selected, b);
    return s;
  }

  /// Frame space: one block's rows and its blocks of the centred frame Gram (see the top).
  struct FrameFold {
    std::vector<Index> train, test;  // rows of the data
    Eigen::MatrixXd gc_rr, gc_tr;    // the centred frame Gram's blocks [n_r, n_r], [n_t, n_r]
    double trace_tt = 0;             // tr(Gc_TT)
  };
  bool frame_space() const { return !grams_; }
  /// Frame space only: block b's fold (greedy's frame-space criterion reads it).
  const FrameFold& frame_fold(std::size_t b) const { return folds_[b]; }

 private:
  using Fold = FrameFold;

  void build_frames(const EvaluationData& d, const std::vector<Index>& fold_begin) {
    ridge_ = d.protocol.ridge;
    const Eigen::MatrixXd& g = d.frame_gram;
    const Index n = d.frame_count();
    if (g.rows() != n || g.cols() != n)
      throw invalid_input("evaluate.frame_gram", "frame-space data without its frame Gram [" + std::to_string(n) +
                                                     ", " + std::to_string(n) + "]");
    for (std::size_t b = 0; b + 1 < fold_begin.size(); ++b) {
      Fold f;
      const Index b0 = fold_begin[b], b1 = fold_begin[b + 1];
      for (Index i = 0; i < n; ++i) (i >= b0 && i < b1 ? f.test : f.train).push_back(i);
      const Index nr = Index(f.train.size());
      Eigen::VectorXd u = g(Eigen::all, f.train).rowwise().sum() / double(nr);  // d_i . my
      const double mm = u(f.train).sum() / double(nr);                          // |my|^2
      const auto centred = [&](const std::vector<Index>& rows, const std::vector<Index>& cols) {
        Eigen::MatrixXd out = g(rows, cols);
        for (Index i = 0; i < out.rows(); ++i)
          for (Index j = 0; j < out.cols(); ++j)
            out(i, j) += mm - u(rows[std::size_t(i)]) - u(cols[std::size_t(j)]);
        return out;
      };
      f.gc_rr = centred(f.train, f.train);
      f.gc_tr = centred(f.test, f.train);
      f.trace_tt = centred(f.test, f.test).trace();
      folds_.push_back(std::move(f));
    }
  }
  void fill_counts() {
    count_.clear();
    total_ = 0;
    if (grams_) count_ = grams_->count;
    else
      for (const Fold& f : folds_) count_.push_back(Index(f.test.size()));
    for (Index c : count_) total_ += c;
  }

  const EvaluationData* data_ = nullptr;
  std::shared_ptr<const FoldGrams> grams_;  // dense form
  std::vector<Fold> folds_;                 // frame space
  double ridge_ = 0;
  std::vector<Index> count_;
  Index total_ = 0;
};

}  // namespace optimark
