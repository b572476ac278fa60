// The built-in layout methods behind the seam (select/method.hpp); select/registry.hpp names them:
//   seed       the paper's method (layout.hpp), its refinement searched for K markers, on the
//              training frames as a capture of their own (stride 1: they are already every
//              stride-th kept frame); its clusters are its own
//   random     K markers drawn uniformly (baselines.hpp random_markers), seeded
//   farthest   farthest-point sampling on the rest pose (baselines.hpp)
//   kmedoids   k-medoids on the correlation distance 1 - R/3 (baselines.hpp; CLARA in frame space)
//   qr         QR pivoting on the top 3K right singular vectors (baselines.hpp, PySensors' recipe)
//   greedy     greedy forward selection on the cross-validated error (greedy.hpp)
//   variance   conditional-variance greedy + exchange (optimizer.hpp), honours every constraint
// Methods without clusters of their own get each marker's most correlated layout marker
// (with_clusters).
#pragma once

#include <Eigen/SVD>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../fast/simd_covariance.hpp"
#include "../layout.hpp"
#include "../regions.hpp"
#include "../types.hpp"
#include "baselines.hpp"
#include "greedy.hpp"
#include "method.hpp"
#include "optimizer.hpp"

namespace optimark {

/// The seed method (docs/method.md) through the seam. `capture` (the capture the evaluation
/// data was prepared from) must outlive the method; `regions` are its region map.
class SeedMethod : public LayoutMethod {
 public:
  SeedMethod(const Capture& capture, RegionMap regions, LayoutParameters parameters = {}, int threads = 1)
      : capture_(capture), regions_(std::move(regions)), parameters_(parameters), threads_(threads) {}

  std::string name() const override { return "seed"; }

  ClusteredLayout choose(const EvaluationData& training, Index k, const SelectionConstraints&) const override {
    // The training frames as a capture of their own (every capture marker, so the region map
    // resolves as on the whole capture).
    Capture sub;
    sub.marker_names = capture_.marker_names;
    sub.frame_rate = capture_.frame_rate;
    sub.source = capture_.source;
    sub.positions.resize(training.frame_count(), capture_.positions.cols());
    for (Index i = 0; i < training.frame_count(); ++i)
      sub.positions.row(i) = capture_.positions.row(training.frames[std::size_t(i)]);
    LayoutParameters p = parameters_;
    p.stride = 1;
    p.target_count = k;
    const LayoutResult layout = LayoutOptimizer<>(p, {}, {}, SimdCovariance(threads_)).run(sub, regions_);
    // Its markers and its own clusters, as positions in the layout.
    ClusteredLayout l;
    const NameIndex index(training.markers);
    const auto find = [&](const std::string& n) {
      const Index j = index.find(n);
      if (j < 0) throw invalid_input("select.seed", "seed layout marker '" + n + "' is not an evaluated marker");
      return j;
    };
    for (const auto& lm : layout.layout) l.selected.push_back(find(lm.name));
    l.owner.assign(std::size_t(training.marker_count()), -1);
    for (const auto& r : layout.regions)
      for (const auto& c : r.clustering.clusters) {
        const Index rep = find(r.markers[std::size_t(c.representative)]);
        const Index pos = Index(std::find(l.selected.begin(), l.selected.end(), rep) - l.selected.begin());
        for (Index member : c.members) l.owner[std::size_t(find(r.markers[std::size_t(member)]))] = pos;
      }
    l.details = {{"refinement", layout.refinement}};
    l.flags = {{"exact_count", layout.target.exact}};
    return l;
  }

 private:
  const Capture& capture_;
  RegionMap regions_;
  LayoutParameters parameters_;
  int threads_;
};

/// K markers drawn uniformly with `seed` (the same layout in every fold: it never looks at the motion).
class RandomMethod : public LayoutMethod {
 public:
  explicit RandomMethod(std::uint64_t seed = 1) : seed_(seed) {}
  std::string name() const override { return "random"; }
  bool looks_at_motion() const override { return false; }
  ClusteredLayout choose(const EvaluationData& training, Index k, const SelectionConstraints&) const override {
    return with_clusters(training, random_markers(training.marker_count(), k, seed_));
  }

 private:
  std::uint64_t seed_;
};

/// Farthest-point sampling on the rest pose (frame t_0, shared by every fold).
class FarthestMethod : public LayoutMethod {
 public:
  std::string name() const override { return "farthest"; }
  bool looks_at_motion() const override { return false; }
  ClusteredLayout choose(const EvaluationData& training, Index k, const SelectionConstraints&) const override {
    return with_clusters(training, farthest_point_order(training.rest, k));
  }
};

/// CLARA (L. Kaufman, P. J. Rousseeuw, "Finding groups in data", 1990, ch. 3): k-medoids
/// (baselines.hpp) on samples of the markers, the medoids of each sample judged by their total
/// correlation distance over every marker; the best of `samples` samples of min(M, 40 + 2K)
/// markers. Sample 0 is drawn with random_markers(seed), each later sample (seed + s) holds the
/// best medoids so far and a fresh draw of the other markers, so the cost never rises. Ties:
/// the earlier sample. Memory O(sample^2 + M K), time O(samples (sample^2 N + M K N)).
/// Deterministic (splitmix64). Returns the medoids in ascending order.
inline std::vector<Index> clara_medoids(const EvaluationData& d, Index k, Index samples = 5, std::uint64_t seed = 1) {
  const Index m = d.marker_count();
  detail::check_count(k, m, "k-medoids");
  const Index size = std::min(m, 40 + 2 * k);
  std::vector<Index> best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (Index s = 0; s < samples; ++s) {
    std::vector<Index> sample = best, others;
    std::vector<bool> in(std::size_t(m), false);
    for (Index j : best) in[std::size_t(j)] = true;
    for (Index j = 0; j < m; ++j)
      if (!in[std::size_t(j)]) others.push_back(j);
    for (Index i : random_markers(Index(others.size()), size - Index(best.size()), seed + std::uint64_t(s)))
      sample.push_back(others[std::size_t(i)]);
    std::sort(sample.begin(), sample.end());
    const Eigen::MatrixXd distance = (1.0 - similarity_block(d, sample, sample).array() / 3.0).matrix();
    std::vector<Index> med;
    for (Index i : k_medoids(distance, k).medoids) med.push_back(sample[std::size_t(i)]);
    const Eigen::MatrixXd r = similarity_columns(d, med);  // [M, K]
    double cost = 0;
    for (Index j = 0; j < m; ++j) cost += 1.0 - r.row(j).maxCoeff() / 3.0;
    if (cost < best_cost) {
      best_cost = cost;
      best = med;
    }
    if (size == m) break;  // the sample is every marker: PAM itself
  }
  return best;
}

/// k-medoids on the correlation distance 1 - R/3 of the training frames: PAM on the whole
/// [M, M] distance in the dense form, CLARA (clara_medoids) in frame space.
class KMedoidsMethod : public LayoutMethod {
 public:
  std::string name() const override { return "kmedoids"; }
  ClusteredLayout choose(const EvaluationData& training, Index k, const SelectionConstraints&) const override {
    if (training.frame_space) return with_clusters(training, clara_medoids(training, k));
    const Eigen::MatrixXd distance = (1.0 - training.similarity.array() / 3.0).matrix();
    return with_clusters(training, k_medoids(distance, k).medoids);
  }
};

/// QR pivoting on the training displacements' top singular vectors; prepare() computes the SVD
/// once. `Svd` is the decomposition (Eigen::BDCSVD; Eigen::JacobiSVD is slower and more exact).
/// A template also so that only the translation units that build a QR method compile the SVD
/// (BDCSVD costs about 16 s of compile time per unit with GCC 12, even -fsyntax-only).
template <typename Svd = Eigen::BDCSVD<Eigen::MatrixXd>>
class BasicQrMethod : public PreparedMethod {
 public:
  std::string name() const override { return "qr"; }
  std::unique_ptr<LayoutChooser> prepare(const EvaluationData& training, const SelectionConstraints&) const override {
    struct Chooser : LayoutChooser {
      const EvaluationData& data;
      Eigen::MatrixXd v;
      // Frame space (N < 3M): the SVD through a QR of the displacements' transpose.
      explicit Chooser(const EvaluationData& d)
          : data(d),
            v(d.frame_space ? wide_right_singular_vectors<Svd>(d.displacement)
                            : Eigen::MatrixXd(Svd(d.displacement, Eigen::ComputeThinV).matrixV())) {}
      ClusteredLayout choose(Index k) override {
        return with_clusters(data, qr_markers(data.displacement, k, &v, data.frame_space));
      }
    };
    return std::make_unique<Chooser>(training);
  }
};
using QrMethod = BasicQrMethod<>;

/// Greedy forward selection on the cross-validated error of the training blocks; prepare()
/// shares one greedy path across K. Its pairs and region rule are its own options (it does not
/// honour fixed or forbidden markers).
class GreedyMethod : public PreparedMethod {
 public:
  explicit GreedyMethod(GreedyOptions options = {}) : options_(std::move(options)) {}
  std::string name() const override { return "greedy"; }
  std::unique_ptr<LayoutChooser> prepare(const EvaluationData& training, const SelectionConstraints&) const override {
    struct Chooser : LayoutChooser {
      const EvaluationData& data;
      GreedySelector selector;
      Chooser(const EvaluationData& d, const GreedyOptions& o) : data(d), selector(d, o) {}
      ClusteredLayout choose(Index k) override {
        const GreedyResult g = selector.select(k);
        ClusteredLayout l = with_clusters(data, g.markers);
        l.details = {{"cv_rmse_mm", g.cv_rmse.empty() ? 0.0 : g.cv_rmse.back()}};
        l.flags = {{"region_minimum_met", g.region_minimum_met}};
        return l;
      }
    };
    return std::make_unique<Chooser>(training, options_);
  }
  const GreedyOptions& options() const { return options_; }

 private:
  GreedyOptions options_;
};

/// Conditional-variance greedy + exchange (optimizer.hpp); honours every constraint.
class VarianceMethod : public PreparedMethod {
 public:
  explicit VarianceMethod(ConditionalVarianceOptions options = {}, std::string name = "variance")
      : options_(options), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  bool honours_constraints() const override { return true; }
  std::unique_ptr<LayoutChooser> prepare(const EvaluationData& training,
                                         const SelectionConstraints& c) const override {
    struct Chooser : LayoutChooser {
      const EvaluationData& data;
      ConditionalVarianceSelector selector;
      Chooser(const EvaluationData& d, const SelectionConstraints& c, const ConditionalVarianceOptions& o)
          : data(d), selector(d, c, o) {}
      ClusteredLayout choose(Index k) override {
        const OptimizedLayout o = selector.select(k);
        ClusteredLayout l = with_clusters(data, o.markers);
        l.details = {{"objective_mm2", o.objective_mm2},
                     {"greedy_objective_mm2", o.greedy_objective_mm2},
                     {"total_variance_mm2", o.total_variance_mm2},
                     {"exchanges", double(o.exchanges)}};
        l.flags = {{"region_minimum_met", o.region_minimum_met}};
        return l;
      }
    };
    return std::make_unique<Chooser>(training, c, options_);
  }

 private:
  ConditionalVarianceOptions options_;
  std::string name_;
};

}  // namespace optimark
