// Method steps 1-10 per region: the layout pipeline, and the target-count search.
//
// Recipe:
//   optimark::LayoutParameters params;           // stride 5, refinement 1.0
//   auto result = optimark::compute_layout(capture, regions, params);
//   for (const auto& m : result.layout) ...      // name, region, position at t_0 (mm)
//
// LayoutOptimizer<Scalar, Metric, ClusterPolicy, Kernel> is the configurable form: Scalar is
// the precision of the correlation (float or double), Metric consolidates the per-axis
// correlations (PearsonSum), ClusterPolicy clusters each region (SeedClustering), Kernel
// computes covariances (SimdCovariance, fast/default_kernel.hpp: the fused AVX-512 / AVX2 /
// portable kernel, 1 thread unless constructed with more; RankUpdateCovariance and
// NaiveCovariance give the same clusters, correlations within rounding).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cluster.hpp"
#include "correlation.hpp"
#include "covariance.hpp"
#include "displacement.hpp"
#include "errors.hpp"
#include "clean/pairwise.hpp"
#include "fast/default_kernel.hpp"
#include "fast/matrix_free.hpp"
#include "regions.hpp"
#include "sample.hpp"
#include "types.hpp"

namespace optimark {

/// Parameters of the layout method (method.md "Input").
struct LayoutParameters {
  /// Use frames 0, stride, 2*stride, ... (>= 1). default = 5.
  Index stride = 5;
  /// Refinement factor f: threshold tau = f * mean correlation (> 0, finite). Larger f,
  /// stricter threshold, more markers. default = 1.0. Ignored when target_count > 0.
  double refinement = 1.0;
  /// When > 0: search the refinement factor so that the layout has this many markers (or the
  /// closest reachable count; see LayoutResult::target). default = 0 (off).
  Index target_count = 0;
  /// Gap rule: false = listwise deletion (method.md, default); true = pairwise-complete
  /// correlation (clean/pairwise.hpp), each pair over the sampled frames where both are present.
  bool pairwise_complete = false;
  /// Regions of more than this many markers are clustered matrix-free (fast/matrix_free.hpp: rows
  /// of R on demand, O(K m N) time, O(K m + N m) memory for a policy that reads K rows), with
  /// any cluster policy, when pairwise_complete is false (pairwise-complete gaps always form R;
  /// with target_count the factor is then searched by bisection, search_count_matrix_free). The metric must then be a per-axis
  /// weighted sum of Pearson correlations (is_axis_weighted_metric: PearsonSum, PearsonMean, a
  /// metric with axis_weights()); run() refuses any other, such as RvCoefficient, with
  /// invalid_input "parameters.matrix_free_metric" rather than form an m x m matrix the
  /// threshold was set to avoid. 0 = never (always form R). default = 4096.
  Index matrix_free_threshold = 4096;
  /// Target-count mode on the matrix-free path: the correlation rows kept between the
  /// clusterings of the bisection, in bytes, per region above the matrix-free threshold
  /// (least recently used rows go first; a clustering
  /// keeps the rows it reads while it runs, one per cluster it forms). Nearby factors share
  /// most representatives, so kept rows are not computed again. 0 = keep none between
  /// clusterings. default = 256 MiB (335 rows at 100,000 markers in double).
  std::size_t row_cache_bytes = std::size_t(256) << 20;
};

/// What the analysis stage (steps 1-7) gives for one region; independent of the refinement.
template <typename Scalar>
struct RegionAnalysis {
  RegionSample<Scalar> sample;
  Matrix<Scalar> similarity;     // R, size = [m, m]
  Eigen::VectorXd displacement;  // d, size = [m], mm
  double mean_correlation = 0;   // mu (0 when m = 1)
};

/// One region's outcome.
struct RegionLayout {
  std::string name;
  std::vector<std::string> markers;  // the region's markers, in its order
  std::vector<Index> marker_indices; // their capture indices
  Index frames_sampled = 0;          // every stride-th frame
  Index frames_used = 0;             // after listwise deletion (N)
  Index rest_frame = 0;              // t_0, the capture frame of the rest pose
  double mean_correlation = 0;       // mu
  double threshold = 0;              // tau = f * mu
  Eigen::VectorXd displacement;      // d, size = [m], mm
  Clustering clustering;             // region-local indices, clusters in creation order
};

/// One marker of the optimized layout.
struct LayoutMarker {
  std::string name;
  std::string region;
  Index marker = -1;         // capture marker index
  Index cluster = -1;        // cluster number within its region
  Eigen::Vector3d position;  // at the region's rest frame t_0, mm
};

/// The result of the target-count search (LayoutParameters::target_count > 0).
struct TargetSearch {
  Index requested = 0;  // K asked for
  Index achieved = 0;   // marker count of the returned layout
  bool exact = false;   // achieved == requested
  Index candidates = 0; // refinement factors tried
  /// true: every reachable count was tried (the breakpoint search); false: a bisection on f (a
  /// region above matrix_free_threshold), which may stop near K where some factor gives K.
  bool exhaustive = true;
  /// The bisection only (exhaustive = false): correlation rows computed (a row evicted and
  /// needed again counted again), the bound on the rows kept between clusterings
  /// (LayoutParameters::row_cache_bytes), and the most bytes of rows kept at once, all regions together.
  Index rows_computed = 0;
  std::size_t row_cache_limit_bytes = 0;
  std::size_t row_cache_peak_bytes = 0;
};

struct LayoutResult {
  LayoutParameters parameters;
  std::string metric;             // the metric policy's name
  std::string kernel;             // the covariance kernel (kernel_description: "simd-avx512", ...)
  double refinement = 1.0;        // the factor used (the searched one in target-count mode)
  TargetSearch target;            // filled in target-count mode
  std::vector<RegionLayout> regions;
  std::vector<LayoutMarker> layout;  // representatives, region by region, creation order
  std::vector<std::string> excluded; // capture markers in no region
};

namespace detail {
inline void validate_parameters(const LayoutParameters& p) {
  require_stride(p.stride);
  if (!std::isfinite(p.refinement) || !(p.refinement > 0))
    throw invalid_input("parameters.refinement",
                        "refinement factor must be a positive finite number, got " +
                            std::to_string(p.refinement));
  if (p.matrix_free_threshold < 0)
    throw invalid_input("parameters.matrix_free_threshold",
                        "matrix-free threshold must be 0 (off) or a marker count, got " +
                            std::to_string(p.matrix_free_threshold));
  if (p.target_count < 0)
    throw invalid_input("parameters.target_count",
                        "target count must be positive (or 0 for off), got " +
                            std::to_string(p.target_count));
}

/// A region's outcome before clustering: names, frame counts, t_0 = frames[0], mu, tau = f * mu.
inline RegionLayout region_layout(const Capture& capture, const std::string& name, const std::vector<Index>& markers,
                                  Index frames_sampled, const std::vector<Index>& frames, double mean_correlation,
                                  double f, const Eigen::VectorXd& displacement) {
  RegionLayout region;
  region.name = name;
  region.marker_indices = markers;
  for (Index m : markers) region.markers.push_back(capture.marker_names[std::size_t(m)]);
  region.frames_sampled = frames_sampled;
  region.frames_used = Index(frames.size());
  region.rest_frame = frames.front();
  region.mean_correlation = mean_correlation;
  region.threshold = f * mean_correlation;
  region.displacement = displacement;
  return region;
}

/// Appends a clustered region to `result`, and its representatives to the layout (creation
/// order, positions at t_0).
inline void add_region(const Capture& capture, RegionLayout region, LayoutResult& result) {
  for (std::size_t k = 0; k < region.clustering.clusters.size(); ++k) {
    const Index m = region.marker_indices[std::size_t(region.clustering.clusters[k].representative)];
    result.layout.push_back(LayoutMarker{capture.marker_names[std::size_t(m)], region.name, m, Index(k),
                                         capture.point(region.rest_frame, m)});
  }
  result.regions.push_back(std::move(region));
}
}  // namespace detail

template <typename Scalar = double, typename Metric = PearsonSum,
          typename ClusterPolicy = SeedClustering, typename Kernel = DefaultKernel>
class LayoutOptimizer {
  static_assert(std::is_same<Scalar, float>::value || std::is_same<Scalar, double>::value,
                "LayoutOptimizer: Scalar must be float or double");
  static_assert(is_layout_metric<Metric, Scalar, Kernel>::value,
                "LayoutOptimizer: the metric must give one matrix, by consolidating the per-axis "
                "correlations (consolidate() returning Matrix<Scalar>) or from the sample "
                "(similarity(sample, kernel)): clustering needs one similarity per marker pair. "
                "PearsonPerAxis gives three; use PearsonSum, PearsonMean or RvCoefficient.");
  static constexpr bool sample_metric = is_sample_metric<Metric, Scalar, Kernel>::value;

 public:
  /// `kernel`: the covariance kernel and its settings (SimdCovariance(threads) for a team of
  /// threads per product; results are bitwise identical for any thread count). default =
  /// Kernel{} (SimdCovariance: 1 thread, the best instruction set of this CPU).
  explicit LayoutOptimizer(LayoutParameters parameters = {}, Metric metric = {},
                           ClusterPolicy policy = {}, Kernel kernel = Kernel())
      : parameters_(parameters), metric_(std::move(metric)), policy_(std::move(policy)),
        kernel_(std::move(kernel)) {
    detail::validate_parameters(parameters_);
    // Pairwise-complete gaps give per-axis correlations only; a sample metric needs the
    // complete frames.
    if (sample_metric && parameters_.pairwise_complete)
      throw invalid_input("parameters.pairwise_metric",
                          std::string("metric '") + Metric::name +
                              "' needs complete frames: it cannot run with pairwise-complete gaps");
  }

  const LayoutParameters& parameters() const { return parameters_; }
  const Metric& metric() const { return metric_; }
  Metric& metric() { return metric_; }
  const ClusterPolicy& cluster_policy() const { return policy_; }
  ClusterPolicy& cluster_policy() { return policy_; }
  const Kernel& kernel() const { return kernel_; }
  Kernel& kernel() { return kernel_; }

  /// Steps 1-7 for every region of `regions` (resolved against `capture`).
  std::vector<RegionAnalysis<Scalar>> analyze(const Capture& capture,
                                              const ResolvedRegions& regions) const {
    std::vector<RegionAnalysis<Scalar>> out;
    // A copy per call: kernels keep workspaces (compute() is not const), and analyze() is
    // const so that one optimizer may serve several threads.
    Kernel local = kernel_;
    for (const ResolvedRegion& region : regions.regions) {
      RegionAnalysis<Scalar> a;
      a.sample = sample_region<Scalar>(capture, region, parameters_.stride, !parameters_.pairwise_complete);
      if (parameters_.pairwise_complete) {
        AxisCorrelations<Scalar> r;
        for (std::size_t ax = 0; ax < 3; ++ax) r[ax] = pearson_pairwise_complete(a.sample.axis[ax]);
        if constexpr (!sample_metric) a.similarity = metric_.consolidate(std::move(r));
      } else {
        a.similarity = correlation(a.sample, metric_, local);
      }
      a.displacement = max_displacement(a.sample);
      a.mean_correlation = mean_off_diagonal(a.similarity);
      out.push_back(std::move(a));
    }
    return out;
  }

  /// Steps 6-10 at refinement factor f, on analysed regions.
  LayoutResult cluster(const Capture& capture, const ResolvedRegions& regions,
                       const std::vector<RegionAnalysis<Scalar>>& analyses, double f) const {
    LayoutResult result = empty_result(regions, f);
    for (std::size_t r = 0; r < analyses.size(); ++r) {
      const RegionAnalysis<Scalar>& a = analyses[r];
      RegionLayout region = detail::region_layout(capture, a.sample.region, a.sample.markers, a.sample.sampled_frames,
                                                  a.sample.frames, a.mean_correlation, f, a.displacement);
      policy_(ClusterProblem<Scalar>(a.similarity, a.displacement, region.threshold), region.clustering);
      detail::add_region(capture, std::move(region), result);
    }
    return result;
  }

  /// The whole method: validate, analyse, cluster at the refinement factor (or search the
  /// factor for parameters().target_count markers).
  LayoutResult run(const Capture& capture, const RegionMap& map) const {
    validate_capture(capture);
    const ResolvedRegions regions = resolve_regions(capture, map);
    if (parameters_.target_count > 0 && !parameters_.pairwise_complete) {
      if constexpr (matrix_free_metric) {
        for (const ResolvedRegion& r : regions.regions)
          if (above_matrix_free_threshold(r)) return search_count_matrix_free(capture, regions);
      }
    }
    if (parameters_.target_count == 0 && !parameters_.pairwise_complete) {
      for (const ResolvedRegion& r : regions.regions)
        if (above_matrix_free_threshold(r)) {
          if constexpr (matrix_free_metric) return run_matrix_free(capture, regions);
          else
            throw invalid_input(
                "parameters.matrix_free_metric",
                std::string("metric '") + Metric::name + "' has no matrix-free path (it is not a per-axis weighted "
                "sum of Pearson correlations: no axis_weights()), and region '" + r.name + "' has " +
                std::to_string(r.markers.size()) + " markers, above matrix_free_threshold = " +
                std::to_string(parameters_.matrix_free_threshold) + "; use a metric with axis weights "
                "(pearson-sum, pearson-mean), or set matrix_free_threshold = 0 to form the " +
                std::to_string(r.markers.size()) + " x " + std::to_string(r.markers.size()) + " matrix");
        }
    }
    const auto analyses = analyze(capture, regions);
    if (parameters_.target_count == 0) return cluster(capture, regions, analyses, parameters_.refinement);
    return search_count(capture, regions, analyses);
  }

 private:
  static constexpr bool matrix_free_metric = is_axis_weighted_metric<Metric, Scalar>::value;

  bool above_matrix_free_threshold(const ResolvedRegion& r) const {
    return parameters_.matrix_free_threshold > 0 && Index(r.markers.size()) > parameters_.matrix_free_threshold;
  }

  /// run() when some region exceeds matrix_free_threshold: those regions matrix-free, the
  /// others as in analyze() + cluster(), at parameters().refinement.
  LayoutResult run_matrix_free(const Capture& capture, const ResolvedRegions& regions) const {
    LayoutResult result = empty_result(regions, parameters_.refinement);
    for (const ResolvedRegion& r : regions.regions) {
      if (!above_matrix_free_threshold(r)) {
        ResolvedRegions one;
        one.regions.push_back(r);
        LayoutResult part = cluster(capture, one, analyze(capture, one), parameters_.refinement);
        for (auto& marker : part.layout) result.layout.push_back(std::move(marker));
        result.regions.push_back(std::move(part.regions.front()));
        continue;
      }
      const MatrixFreeCorrelation<Scalar, Metric> mf(capture, r, parameters_.stride, metric_);
      RegionLayout region = detail::region_layout(capture, r.name, r.markers, mf.sampled_frames(), mf.frames(),
                                                  mf.mean_correlation(), parameters_.refinement, mf.displacement());
      policy_(ClusterProblem<Scalar>(mf, mf.displacement(), region.threshold), region.clustering);
      detail::add_region(capture, std::move(region), result);
    }
    return result;
  }

  /// Target-count mode with a region above matrix_free_threshold: the breakpoints f = R_ij / mu
  /// would need every R_ij of that region (the m x m matrix the threshold avoids), so the factor
  /// is searched by bisection instead. The count at f is the clusters of every region. From the
  /// requested refinement, halve f until the count is at most K and double it until it is at
  /// least K (30 steps each at most), then 48 bisection steps or until the count is K. Chosen:
  /// the count closest to K among the factors tried (ties: the factor closest to the requested
  /// refinement, then the smaller). Counts are not monotone in f, so this can stop one or two
  /// from K where the breakpoint search of a small region would reach K exactly;
  /// LayoutResult::target says so, as it does there.
  ///
  /// Cost: O(K) rows per clustering. The choice is the least of the factors tried under the
  /// order (|count - K|, |f - refinement|, f), so a count only matters up to "too many": each
  /// factor is counted with a cap, K + the least |count - K| counted exactly so far (2K before
  /// any), and a clustering that has formed more clusters than that stops (count_clusters,
  /// cluster.hpp: the greedy alone, since reallocation keeps the count). A capped count is
  /// then worse than the best one, so the factor chosen, and the layout, are the uncapped
  /// search's. (Were every count capped, the capped factors are counted again without a cap.)
  /// Rows are kept across factors up to LayoutParameters::row_cache_bytes (MatrixFreeCorrelation::
  /// trim between clusterings): at a factor just above those that give few clusters, a real
  /// face's greedy would otherwise found thousands, each a row kept for good.
  LayoutResult search_count_matrix_free(const Capture& capture, const ResolvedRegions& regions) const {
    const Index k = parameters_.target_count;
    Index total_markers = 0;
    for (const ResolvedRegion& r : regions.regions) total_markers += Index(r.markers.size());
    if (k > total_markers)
      throw invalid_input("parameters.target_count", "target count " + std::to_string(k) + " exceeds the " +
                                                         std::to_string(total_markers) + " markers in the regions");
    // Per region: its matrix-free rows, or (small regions) its analysis.
    std::vector<std::unique_ptr<MatrixFreeCorrelation<Scalar, Metric>>> free(regions.regions.size());
    std::vector<RegionAnalysis<Scalar>> dense(regions.regions.size());
    for (std::size_t g = 0; g < regions.regions.size(); ++g) {
      const ResolvedRegion& r = regions.regions[g];
      if (above_matrix_free_threshold(r)) {
        free[g] = std::make_unique<MatrixFreeCorrelation<Scalar, Metric>>(capture, r, parameters_.stride, metric_);
      } else {
        ResolvedRegions one;
        one.regions.push_back(r);
        dense[g] = std::move(analyze(capture, one).front());
      }
    }
    const auto problem = [&](std::size_t g, double f) {
      return free[g] ? ClusterProblem<Scalar>(*free[g], free[g]->displacement(), f * free[g]->mean_correlation())
                     : ClusterProblem<Scalar>(dense[g].similarity, dense[g].displacement, f * dense[g].mean_correlation);
    };
    // Between clusterings: each region's rows kept, bounded. Rows only accumulate between two
    // trims, so the most bytes kept at once is what the regions hold together just before one.
    std::size_t peak_bytes = 0;
    const auto trim = [&] {
      std::size_t kept = 0;
      for (const auto& mf : free)
        if (mf) kept += std::size_t(mf->rows_kept()) * mf->row_bytes();
      peak_bytes = std::max(peak_bytes, kept);
      for (const auto& mf : free)
        if (mf) mf->trim(parameters_.row_cache_bytes);
    };
    // Every region's clusters at f, or cap + 1 once they are more than cap.
    const auto count_capped = [&](double f, Index cap) {
      Index total = 0;
      for (std::size_t g = 0; g < regions.regions.size() && total <= cap; ++g)
        total += count_clusters(policy_, problem(g, f), cap - total);
      trim();
      return total;
    };
    struct Tried {
      double f;
      Index count;  // exact, or cap + 1 (capped: more than cap)
      bool capped;
    };
    std::vector<Tried> tried;
    Index best_gap = -1;  // the least |count - K| of the exact counts so far; -1 = none yet
    const auto count = [&](double f) {
      const Index cap = k + (best_gap < 0 ? k : best_gap);
      const Index n = count_capped(f, cap);
      tried.push_back(Tried{f, n, n > cap});
      if (n <= cap && (best_gap < 0 || std::abs(n - k) < best_gap)) best_gap = std::abs(n - k);
      return n;  // a capped count is > K, which is all the steps below ask of it
    };
    double lo = parameters_.refinement, hi = parameters_.refinement;
    Index at_lo = count(lo), at_hi = at_lo;
    for (int i = 0; i < 30 && at_lo > k; ++i) at_lo = count(lo /= 2);
    for (int i = 0; i < 30 && at_hi < k; ++i) at_hi = count(hi *= 2);
    for (int i = 0; i < 48 && best_gap != 0 && at_lo < k && at_hi > k; ++i) {
      const double mid = lo + (hi - lo) / 2;
      const Index at = count(mid);
      if (at < k) lo = mid, at_lo = at;
      else hi = mid, at_hi = at;
    }
    // Capped counts exceed K + best_gap (a cap is never below it), so they lose, unless no count
    // was exact: then count those factors again, uncapped.
    if (best_gap < 0)
      for (Tried& t : tried) {
        t.count = count_capped(t.f, total_markers);
        t.capped = false;
      }
    double best_f = parameters_.refinement;
    Index best_count = -1;
    for (const Tried& t : tried) {
      if (t.capped) continue;
      const auto gap = [&](Index n) { return std::abs(n - k); };
      const double dist = std::abs(t.f - parameters_.refinement), best_dist = std::abs(best_f - parameters_.refinement);
      if (best_count < 0 || gap(t.count) < gap(best_count) ||
          (gap(t.count) == gap(best_count) && (dist < best_dist || (dist == best_dist && t.f < best_f)))) {
        best_f = t.f;
        best_count = t.count;
      }
    }
    // The layout at the chosen factor, region by region as cluster() and run_matrix_free() build it.
    LayoutResult result = empty_result(regions, best_f);
    for (std::size_t g = 0; g < regions.regions.size(); ++g) {
      const ResolvedRegion& r = regions.regions[g];
      RegionLayout region =
          free[g] ? detail::region_layout(capture, r.name, r.markers, free[g]->sampled_frames(), free[g]->frames(),
                                          free[g]->mean_correlation(), best_f, free[g]->displacement())
                  : detail::region_layout(capture, dense[g].sample.region, dense[g].sample.markers,
                                          dense[g].sample.sampled_frames, dense[g].sample.frames,
                                          dense[g].mean_correlation, best_f, dense[g].displacement);
      policy_(problem(g, best_f), region.clustering);
      detail::add_region(capture, std::move(region), result);
    }
    trim();
    result.target.requested = k;
    result.target.achieved = Index(result.layout.size());
    result.target.exact = result.target.achieved == k;
    result.target.candidates = Index(tried.size());
    result.target.exhaustive = false;
    for (const auto& mf : free)
      if (mf) result.target.rows_computed += mf->rows_computed();
    result.target.row_cache_limit_bytes = parameters_.row_cache_bytes;
    result.target.row_cache_peak_bytes = peak_bytes;
    return result;
  }

  /// A result at factor f with no region yet: what every way of clustering fills in.
  LayoutResult empty_result(const ResolvedRegions& regions, double f) const {
    LayoutResult result;
    result.parameters = parameters_;
    result.metric = Metric::name;
    result.kernel = kernel_description(kernel_);
    result.refinement = f;
    result.excluded = regions.excluded;
    return result;
  }

  Index count_at(const std::vector<RegionAnalysis<Scalar>>& analyses, double f) const {
    Index total = 0;
    Clustering c;
    for (const auto& a : analyses) {
      policy_(ClusterProblem<Scalar>(a.similarity, a.displacement, f * a.mean_correlation), c);
      total += Index(c.clusters.size());
    }
    return total;
  }

  /// Target-count mode. The count can only change where tau = f * mu crosses some R_ij, that
  /// is at the breakpoints f = R_ij / mu of every region; between two neighbours it is
  /// constant. So the midpoints between consecutive breakpoints (plus one point below the
  /// first and one above the last) try every reachable count. Counts are not monotone in f,
  /// so all are tried (at most max_candidates, evenly spread over the sorted breakpoints).
  /// Chosen: the count closest to K; among those, the factor closest to the requested
  /// refinement; then the smaller factor.
  LayoutResult search_count(const Capture& capture, const ResolvedRegions& regions,
                            const std::vector<RegionAnalysis<Scalar>>& analyses) const {
    const Index k = parameters_.target_count;
    Index total_markers = 0;
    for (const auto& a : analyses) total_markers += a.sample.marker_count();
    if (k > total_markers)
      throw invalid_input("parameters.target_count",
                          "target count " + std::to_string(k) + " exceeds the " +
                              std::to_string(total_markers) + " markers in the regions");
    std::vector<double> breaks;
    for (const auto& a : analyses) {
      if (a.mean_correlation == 0) continue;
      const Index m = a.similarity.rows();
      for (Index j = 0; j < m; ++j)
        for (Index i = 0; i < j; ++i) {
          const double b = double(a.similarity(i, j)) / a.mean_correlation;
          if (std::isfinite(b) && b > 0) breaks.push_back(b);
        }
    }
    std::sort(breaks.begin(), breaks.end());
    breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
    constexpr std::size_t max_candidates = 8192;
    if (breaks.size() > max_candidates) {
      std::vector<double> kept;
      for (std::size_t i = 0; i < max_candidates; ++i)
        kept.push_back(breaks[i * (breaks.size() - 1) / (max_candidates - 1)]);
      breaks.swap(kept);
    }
    std::vector<double> candidates;
    if (breaks.empty()) {
      candidates.push_back(parameters_.refinement);
    } else {
      candidates.push_back(breaks.front() / 2);
      for (std::size_t i = 0; i + 1 < breaks.size(); ++i)
        candidates.push_back(breaks[i] + (breaks[i + 1] - breaks[i]) / 2);
      candidates.push_back(breaks.back() * 2);
    }
    double best_f = candidates.front();
    Index best_count = -1;
    for (double f : candidates) {
      const Index count = count_at(analyses, f);
      const auto gap = [&](Index c) { return std::abs(c - k); };
      const bool better =
          best_count < 0 || gap(count) < gap(best_count) ||
          (gap(count) == gap(best_count) &&
           (std::abs(f - parameters_.refinement) < std::abs(best_f - parameters_.refinement) ||
            (std::abs(f - parameters_.refinement) == std::abs(best_f - parameters_.refinement) &&
             f < best_f)));
      if (better) {
        best_f = f;
        best_count = count;
      }
    }
    LayoutResult result = cluster(capture, regions, analyses, best_f);
    result.target.requested = k;
    result.target.achieved = Index(result.layout.size());
    result.target.exact = result.target.achieved == k;
    result.target.candidates = Index(candidates.size());
    return result;
  }

  LayoutParameters parameters_;
  Metric metric_;
  ClusterPolicy policy_;
  Kernel kernel_;
};

/// The seed method with default policies (double, PearsonSum, SeedClustering, SimdCovariance
/// with 1 thread).
inline LayoutResult compute_layout(const Capture& capture, const RegionMap& regions,
                                   const LayoutParameters& parameters = {}) {
  return LayoutOptimizer<>(parameters).run(capture, regions);
}

}  // namespace optimark
