// Greedy's criterion in frame space (eval/protocol.hpp "Two forms"): the cross-validated squared
// error of the linear map (protocol step 4b) of a layout and of every one-unit extension of it,
// from the frames alone, with nothing of size [3M, 3M] (GramCvCriterion's per-block Grams are
// 10 GB each at 35,709 markers).
//
// The kernel form. For one block with training rows R (n_r) and test rows T (n_t), let Xc be
// the layout's columns on R less their training mean, Ex the same columns on T less that mean,
// K = Xc Xc^T [n_r, n_r], K_TR = Ex Xc^T [n_t, n_r] and lambda the protocol's relative ridge.
// Since (Xc^T Xc + lambda I)^-1 Xc^T = Xc^T (K + lambda I)^-1, the map predicts the test rows'
// displacements about the training mean as H Yc, H = K_TR (K + lambda I)^-1, and the squared
// error over every coordinate is (eval/fold_error.hpp)
//   tr Gc_TT - 2 tr(H Gc_RT) + tr(H Gc_RR H^T),
// Gc the frame Gram about the training mean. Every matrix here is [n_r, n_r] or smaller.
//
// One greedy step scores every candidate unit J (3 or 6 columns Xj, Ej): K' = K + Xj Xj^T,
// K'_TR = K_TR + Ej Xj^T, and the unit's own ridge lambda' (it depends on tr Xj^T Xj). With
// K = V diag(L) V^T once per step, D = (L + lambda')^-1, Z = V^T Xj, U = D Z and
// W = I + Z^T U, Woodbury gives V^T (K' + lambda' I)^-1 V = D - U W^-1 U^T, so that
//   H V = K~ D + E' U^T,  K~ = K_TR V,  E' = (Ej - K~ U) W^-1,
// and with G_RT = V^T Gc_RT, G_RR = V^T Gc_RR V, a_k = (K~^T G_RT^T)_kk, B = G_RR o K~^T K~:
//   tr(H Gc_RT)      = d.a + sum(E' o G_RT^T U),
//   tr(H Gc_RR H^T)  = d^T B d + 2 sum(E' o K~ D G_RR U) + sum(E' o E' U^T G_RR U),
// d the diagonal of D. The products over every candidate column (V^T Xj, K~ U, G_RT^T U, G_RR U,
// K~ D G_RR U) are matrix products over a chunk of candidates at a time; what is left per unit
// is O(n_r |J|^2 + n_t |J|^2). Per block and step: O(n_r^2 q) for q = 3M columns, against the
// dense criterion's O(p^2 q) on its [q, q] Grams.
//
// The kernel K has rank at most p = 3K; where p < n_r the rest of its eigenvalues are zero up to
// rounding, and K_TR vanishes on those directions exactly (K_TR v = Ex Xc^T v, Xc^T v = 0): its
// computed columns there are set to zero rather than divided by lambda'.
//
// Equals the dense criterion and FoldErrors::cv_sse to rounding (tests/eval/frame_space.cpp).
// Needs a ridge > 0: with none, K + lambda' I is singular wherever p < n_r.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "../eval/fold_error.hpp"
#include "../eval/protocol.hpp"

namespace optimark {

class FrameCvCriterion {
 public:
  /// The blocks of `d` (frame space). `d` must outlive the criterion: its displacements are read
  /// at every step.
  explicit FrameCvCriterion(const EvaluationData& d) : data_(&d), errors_(d), ridge_(d.protocol.ridge) {
    if (!d.frame_space)
      throw invalid_input("evaluate.form", "FrameCvCriterion needs frame-space evaluation data (eval/protocol.hpp)");
    if (!(ridge_ > 0))
      throw invalid_input("evaluate.ridge", "greedy in frame space needs a ridge term > 0 (the kernel of a layout of "
                                            "fewer coordinates than training frames is singular without one)");
    const Eigen::MatrixXd& disp = d.displacement;
    const Eigen::RowVectorXd all = disp.colwise().sum();
    for (std::size_t b = 0; b < errors_.blocks(); ++b) {
      const Index b0 = d.fold_begin[b], b1 = d.fold_begin[b + 1];
      const Index nr = d.frame_count() - (b1 - b0);
      mean_.push_back(((all - disp.middleRows(b0, b1 - b0).colwise().sum()) / double(nr)).transpose());
    }
  }

  /// Sum over the blocks of the held-out squared 3D errors (mm^2) of the layout `selected`.
  double sse(const std::vector<Index>& selected) const { return errors_.cv_sse(selected); }

  /// sse(selected + units[u]) for every u (see the top). A unit is one marker or a pair (else
  /// invalid_input "select.units") and must not repeat a marker of `selected`.
  std::vector<double> sse_extended(const std::vector<Index>& selected, const std::vector<std::vector<Index>>& units) const {
    using Mat = Eigen::MatrixXd;
    using Vec = Eigen::VectorXd;
    if (units.empty()) return {};
    for (const auto& u : units)
      if (u.empty() || u.size() > 2)
        throw invalid_input("select.units", "a selection unit is one marker or a left/right pair, got " +
                                                std::to_string(u.size()) + " markers");
    std::vector<double> total(units.size(), 0.0);
    const std::vector<Index> a = detail::marker_columns(selected);
    const Index p = Index(a.size());
    for (std::size_t b = 0; b < errors_.blocks(); ++b) {
      const FoldErrors::FrameFold& f = errors_.frame_fold(b);
      const Vec& mu = mean_[b];
      const Index nr = Index(f.train.size());
      // The current layout's kernel and its eigenbasis.
      const Mat xa = gather(f.train, a, mu), ea = gather(f.test, a, mu);
      const double trace_a = xa.squaredNorm();
      Vec lam = Vec::Zero(nr);
      Mat v = Mat::Identity(nr, nr), kt = Mat::Zero(Index(f.test.size()), nr);
      if (p > 0) {
        const Eigen::SelfAdjointEigenSolver<Mat> eig(xa * xa.transpose());
        lam = eig.eigenvalues().cwiseMax(0.0);
        v = eig.eigenvectors();
        kt.noalias() = (ea * xa.transpose()) * v;
        const double floor = double(nr) * std::numeric_limits<double>::epsilon() * lam.maxCoeff();
        for (Index k = 0; k < nr; ++k)
          if (lam(k) <= floor) {
            lam(k) = 0;
            kt.col(k).setZero();
          }
      }
      const Mat grt = v.transpose() * f.gc_tr.transpose();  // [n_r, n_t]
      const Mat grr = v.transpose() * f.gc_rr * v;          // [n_r, n_r]
      Vec avec(nr);
      for (Index k = 0; k < nr; ++k) avec(k) = kt.col(k).dot(grt.row(k));
      const Mat bm = grr.cwiseProduct(kt.transpose() * kt);

      // The chunk's matrices live in one pool kept across calls: fresh multi-MB temporaries per
      // chunk and per call cost more in page faults and zeroing than the products themselves
      // wherever the allocator hands such blocks back to the system (bench_select_rss 5023 200
      // 40 greedy: 23.7 s with them, 9.7 s with the pool).
      const Index nt = Index(f.test.size());
      std::vector<Index>& cols = cols_;
      std::vector<Index>& offset = offset_;
      for (std::size_t u0 = 0; u0 < units.size(); u0 += chunk_units) {
        const std::size_t u1 = std::min(units.size(), u0 + chunk_units), nu = u1 - u0;
        cols.clear();
        offset.clear();
        for (std::size_t u = u0; u < u1; ++u) {
          offset.push_back(Index(cols.size()));
          for (Index k : units[u])
            for (Index x = 0; x < 3; ++x) cols.push_back(3 * k + x);
        }
        offset.push_back(Index(cols.size()));
        const Index c = Index(cols.size());
        const std::size_t need = std::size_t((5 * nr + 5 * nt) * c + 2 * nr * Index(nu));
        if (pool_.size() < need) pool_.resize(need);
        double* next = pool_.data();
        const auto take = [&next](Index rows, Index columns) {
          Eigen::Map<Mat> m(next, rows, columns);
          next += rows * columns;
          return m;
        };
        Eigen::Map<Mat> xj = take(nr, c), z = take(nr, c), uu = take(nr, c), y = take(nr, c), dy = take(nr, c);
        Eigen::Map<Mat> ej = take(nt, c), ku = take(nt, c), gu = take(nt, c), kdy = take(nt, c), ep = take(nt, c);
        Eigen::Map<Mat> dl = take(nr, Index(nu)), bd = take(nr, Index(nu));
        gather(f.train, cols, mu, xj);
        gather(f.test, cols, mu, ej);
        z.noalias() = v.transpose() * xj;
        for (std::size_t u = 0; u < nu; ++u) {
          const Index o = offset[u], pj = offset[u + 1] - o;
          const double tr = trace_a + xj.middleCols(o, pj).squaredNorm();
          const double lambda = ridge_ * (tr > 0 ? tr / double(p + pj) : 1.0);
          dl.col(Index(u)) = (lam.array() + lambda).inverse().matrix();
          uu.middleCols(o, pj) = dl.col(Index(u)).asDiagonal() * z.middleCols(o, pj);
        }
        ku.noalias() = kt * uu;
        gu.noalias() = grt.transpose() * uu;
        y.noalias() = grr * uu;
        bd.noalias() = bm * dl;
        for (std::size_t u = 0; u < nu; ++u) {
          const Index o = offset[u], pj = offset[u + 1] - o;
          dy.middleCols(o, pj) = dl.col(Index(u)).asDiagonal() * y.middleCols(o, pj);
        }
        kdy.noalias() = kt * dy;
        for (std::size_t u = 0; u < nu; ++u) {
          const Index o = offset[u], pj = offset[u + 1] - o;
          Small w = z.middleCols(o, pj).transpose() * uu.middleCols(o, pj);
          w.diagonal().array() += 1.0;
          const Small uy = uu.middleCols(o, pj).transpose() * y.middleCols(o, pj);
          auto e = ep.middleCols(o, pj);
          e = w.llt().solve((ej.middleCols(o, pj) - ku.middleCols(o, pj)).transpose()).transpose();
          const double cross = dl.col(Index(u)).dot(avec) + e.cwiseProduct(gu.middleCols(o, pj)).sum();
          const double fit = dl.col(Index(u)).dot(bd.col(Index(u))) + 2 * e.cwiseProduct(kdy.middleCols(o, pj)).sum() +
                             e.cwiseProduct(e * uy).sum();
          total[u0 + u] += std::max(f.trace_tt - 2 * cross + fit, 0.0);
        }
      }
    }
    return total;
  }

 private:
  /// Candidates scored per matrix product: their temporaries stay [n_r, 3 x 1024] (a few MB)
  /// whatever the number of markers.
  static constexpr std::size_t chunk_units = 1024;

  /// A unit's [|J|, |J|] blocks (|J| <= 6: two markers), on the stack.
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;

  /// The displacement columns `cols` on the rows `rows`, less the training mean `mu`, into `out`.
  template <typename Out>
  void gather(const std::vector<Index>& rows, const std::vector<Index>& cols, const Eigen::VectorXd& mu,
              Out&& out) const {
    const Eigen::MatrixXd& disp = data_->displacement;
    if (out.rows() != Index(rows.size()) || out.cols() != Index(cols.size())) out.resize(Index(rows.size()), Index(cols.size()));
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const Index col = cols[c];
      for (std::size_t i = 0; i < rows.size(); ++i) out(Index(i), Index(c)) = disp(rows[i], col) - mu(col);
    }
  }
  Eigen::MatrixXd gather(const std::vector<Index>& rows, const std::vector<Index>& cols, const Eigen::VectorXd& mu) const {
    Eigen::MatrixXd out;
    gather(rows, cols, mu, out);
    return out;
  }

  const EvaluationData* data_;
  FoldErrors errors_;
  double ridge_;
  std::vector<Eigen::VectorXd> mean_;  // per block: the training rows' column means [3M]
  // sse_extended's workspace (its chunk matrices, mapped onto the pool): filled by const calls,
  // so a criterion must not be used from two threads at once (as GramCvCriterion's caches).
  mutable std::vector<double> pool_;
  mutable std::vector<Index> cols_, offset_;
};

}  // namespace optimark
