// Tests of the seed method's target-count search at density: count_clusters (cluster.hpp)
// against the full clustering's count and its row bound, MatrixFreeCorrelation::trim
// (fast/matrix_free.hpp), and LayoutOptimizer's bisection (layout.hpp) against a reference
// written here from its documented rule with neither caps nor eviction: the same factors tried,
// the same factor chosen, the same layout, for any row-cache bound; O(K) rows per clustering.
#include <optimark/fast/matrix_free.hpp>
#include <optimark/io/json.hpp>
#include <optimark/layout.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face.hpp>
#include <optimark/synth/face_4d.hpp>

#include <cmath>
#include <doctest/doctest.h>
#include <memory>

using optimark::Index;

namespace target_search_test {
/// Counts every row() call it serves (a matrix provider: what a policy reads).
class CountingRows final : public optimark::SimilarityRows<double> {
 public:
  explicit CountingRows(const Eigen::MatrixXd& r) : r_(r) {}
  Index size() const override { return r_.rows(); }
  Row row(Index i) const override {
    ++reads;
    return Row(r_.data() + i, r_.cols(), Eigen::InnerStride<>(r_.outerStride()));
  }
  mutable Index reads = 0;

 private:
  const Eigen::MatrixXd& r_;
};

/// A policy with no count(): count_clusters must run it.
struct EveryMarkerAlone {
  static constexpr const char* name = "every-marker-alone";
  template <typename Scalar>
  void operator()(const optimark::ClusterProblem<Scalar>& p, optimark::Clustering& c) const {
    c.clusters.clear();
    c.assignment.resize(std::size_t(p.size()));
    for (Index j = 0; j < p.size(); ++j) {
      c.clusters.push_back({j, {j}});
      c.assignment[std::size_t(j)] = j;
    }
  }
};

/// The target-count bisection as layout.hpp documents it, with every factor clustered in full
/// (the seed clustering, on fresh rows: no cap, no eviction) and the choice updated factor by
/// factor: the count closest to K, then the factor closest to the requested refinement, then
/// the smaller.
struct Reference {
  double f = 0;
  Index count = -1, tried = 0;
};

Reference reference_search(const optimark::Capture& capture, const optimark::RegionMap& map,
                           const optimark::LayoutParameters& p) {
  const auto regions = optimark::resolve_regions(capture, map);
  std::vector<std::unique_ptr<optimark::MatrixFreeCorrelation<double>>> free;
  std::vector<optimark::RegionAnalysis<double>> dense;
  for (const auto& r : regions.regions) {
    if (Index(r.markers.size()) > p.matrix_free_threshold) {
      free.push_back(std::make_unique<optimark::MatrixFreeCorrelation<double>>(capture, r, p.stride));
      dense.emplace_back();
    } else {
      optimark::ResolvedRegions one;
      one.regions.push_back(r);
      free.emplace_back();
      dense.push_back(std::move(optimark::LayoutOptimizer<>(p).analyze(capture, one).front()));
    }
  }
  Reference best;
  const Index k = p.target_count;
  const auto count = [&](double f) {
    Index total = 0;
    for (std::size_t g = 0; g < free.size(); ++g) {
      optimark::Clustering c;
      if (free[g]) c = optimark::cluster_matrix_free(*free[g], f * free[g]->mean_correlation());
      else c = optimark::cluster_markers(dense[g].similarity, dense[g].displacement, f * dense[g].mean_correlation);
      total += Index(c.clusters.size());
    }
    ++best.tried;
    const auto gap = [&](Index n) { return std::abs(n - k); };
    const double dist = std::abs(f - p.refinement), best_dist = std::abs(best.f - p.refinement);
    if (best.count < 0 || gap(total) < gap(best.count) ||
        (gap(total) == gap(best.count) && (dist < best_dist || (dist == best_dist && f < best.f))))
      best.f = f, best.count = total;
    return total;
  };
  double lo = p.refinement, hi = p.refinement;
  Index at_lo = count(lo), at_hi = at_lo;
  for (int i = 0; i < 30 && at_lo > k; ++i) at_lo = count(lo /= 2);
  for (int i = 0; i < 30 && at_hi < k; ++i) at_hi = count(hi *= 2);
  for (int i = 0; i < 48 && best.count != k && at_lo < k && at_hi > k; ++i) {
    const double mid = lo + (hi - lo) / 2;
    const Index at = count(mid);
    if (at < k) lo = mid, at_lo = at;
    else hi = mid, at_hi = at;
  }
  return best;
}

/// The search's result against the reference, and against the layout clustered at its factor.
void check_search(const optimark::Capture& capture, const optimark::RegionMap& map, optimark::LayoutParameters p) {
  const Reference ref = reference_search(capture, map, p);
  const optimark::LayoutResult got = optimark::LayoutOptimizer<>(p).run(capture, map);
  CHECK_FALSE(got.target.exhaustive);
  CHECK(got.refinement == ref.f);  // bit for bit: the same factors tried, the same one chosen
  CHECK(got.target.candidates == ref.tried);
  CHECK(got.target.achieved == ref.count);
  CHECK(Index(got.layout.size()) == ref.count);
  optimark::LayoutParameters at = p;
  at.target_count = 0;
  at.refinement = ref.f;
  const optimark::LayoutResult plain = optimark::LayoutOptimizer<>(at).run(capture, map);
  REQUIRE(plain.layout.size() == got.layout.size());
  for (std::size_t i = 0; i < plain.layout.size(); ++i) CHECK(plain.layout[i].name == got.layout[i].name);
  REQUIRE(plain.regions.size() == got.regions.size());
  for (std::size_t g = 0; g < plain.regions.size(); ++g)
    CHECK(plain.regions[g].clustering.assignment == got.regions[g].clustering.assignment);
  // O(K) rows per clustering: each count reads at most its cap (<= 2K) rows, the final
  // clustering one per cluster; so even with nothing kept between clusterings the rows computed
  // are at most (factors + 1) * max(2K, achieved).
  const Index per = std::max<Index>(2 * p.target_count, got.target.achieved);
  CHECK(got.target.rows_computed <= (got.target.candidates + 1) * per);
  CHECK(got.target.row_cache_limit_bytes == p.row_cache_bytes);
}

/// One region per 300 markers, so that several sit above a threshold of 250.
optimark::RegionMap bands(const optimark::Capture& c, Index per) {
  optimark::RegionMap map;
  for (Index m = 0; m < c.markers(); ++m) {
    if (m % per == 0) map.regions.push_back({"band" + std::to_string(m / per), {}});
    map.regions.back().markers.push_back(c.marker_names[std::size_t(m)]);
  }
  return map;
}
}  // namespace target_search_test

TEST_SUITE("matrix_free") {
  TEST_CASE("count_clusters: the full clustering's count up to the cap, cap + 1 beyond, at most cap rows read") {
    using namespace target_search_test;
    const optimark::Capture c = optimark::synthesize_4d_face(150, 40, 2);
    optimark::LayoutParameters p;
    p.stride = 1;
    const auto analysis = optimark::LayoutOptimizer<>(p).analyze(c, optimark::resolve_regions(c, optimark::RegionMap::single(c)));
    const auto& a = analysis.front();
    static_assert(optimark::detail::has_count<optimark::SeedClustering, double>::value, "the seed clustering counts");
    static_assert(optimark::detail::has_count<optimark::GreedyMaxDisplacement, double>::value, "the greedy counts");
    static_assert(!optimark::detail::has_count<optimark::Reallocation, double>::value, "reallocation builds nothing");
    static_assert(!optimark::detail::has_count<optimark::Compose<optimark::Reallocation, optimark::GreedyMaxDisplacement>,
                                               double>::value,
                  "a composition counts only when its first policy counts and the others keep the count");
    int tried = 0;
    for (double f : {0.3, 1.0, 1.3, 1.6, 1.75, 1.9}) {
      const double tau = f * a.mean_correlation;
      const Index full = Index(optimark::cluster_markers(a.similarity, a.displacement, tau).clusters.size());
      CAPTURE(f);
      for (Index cap = 0; cap <= full + 2; ++cap) {
        CountingRows rows(a.similarity);
        const optimark::ClusterProblem<double> problem(rows, a.displacement, tau);
        const Index n = optimark::count_clusters(optimark::SeedClustering{}, problem, cap);
        CHECK(n == std::min(full, cap + 1));
        CHECK(rows.reads <= std::min(full, cap));  // one row per cluster formed, none past the cap
        ++tried;
      }
      // A policy without count(): run in full, its count capped the same way.
      const optimark::ClusterProblem<double> problem(a.similarity, a.displacement, tau);
      CHECK(optimark::count_clusters(EveryMarkerAlone{}, problem, 10) == 11);
      CHECK(optimark::count_clusters(EveryMarkerAlone{}, problem, 1000) == 150);
    }
    CHECK(tried > 50);
  }

  TEST_CASE("MatrixFreeCorrelation::trim evicts the least recently used rows; a row asked again is the same") {
    const optimark::Capture c = optimark::synthesize_4d_face(300, 30, 5);
    const auto resolved = optimark::resolve_regions(c, optimark::RegionMap::single(c));
    const optimark::MatrixFreeCorrelation<double> mf(c, resolved.regions[0], 1);
    CHECK(mf.row_bytes() == 300 * sizeof(double));
    const std::vector<double> first(mf.row(7).data(), mf.row(7).data() + 300);
    mf.row(20);
    mf.row(40);
    mf.row(7);  // 7 used last: 20 is now the least recently used
    CHECK(mf.rows_kept() == 3);
    CHECK(mf.rows_computed() == 3);
    CHECK(mf.trim(3 * mf.row_bytes()) == 0);  // within the bound: nothing evicted
    CHECK(mf.trim(2 * mf.row_bytes() + 1) == 1);
    CHECK(mf.rows_kept() == 2);
    mf.row(40);  // kept: not computed again
    mf.row(7);
    CHECK(mf.rows_computed() == 3);
    mf.row(20);  // evicted: computed again
    CHECK(mf.rows_computed() == 4);
    CHECK(mf.peak_rows_kept() == 3);
    CHECK(mf.trim(0) == 3);
    CHECK(mf.rows_kept() == 0);
    const auto again = mf.row(7);  // bit for bit the row computed first
    for (Index j = 0; j < 300; ++j) CHECK(again(j) == first[std::size_t(j)]);
    // similarity(i, j) still reads whichever of the two rows is kept.
    CHECK(mf.similarity(100, 7) == again(100));
    CHECK(mf.rows_kept() == 1);
  }

  TEST_CASE("the target-count bisection equals its uncapped reference, for any row-cache bound") {
    using namespace target_search_test;
    // A face-like capture (broad modes: huge counts just above the factors that give few),
    // one region above the threshold.
    const optimark::Capture face = optimark::synthesize_4d_face(1500, 40, 3);
    for (Index k : {1, 3, 10, 25, 60}) {
      for (std::size_t cache : {std::size_t(0), std::size_t(1500 * 8 * 5), std::size_t(256) << 20}) {
        CAPTURE(k);
        CAPTURE(cache);
        optimark::LayoutParameters p;
        p.stride = 1;
        p.target_count = k;
        p.matrix_free_threshold = 1000;
        p.row_cache_bytes = cache;
        check_search(face, optimark::RegionMap::single(face), p);
      }
    }
    // Several regions above the threshold and one below, at another stride and refinement.
    const optimark::Capture dense = optimark::synthesize_dense(1300, 90, 4);
    for (Index k : {4, 9, 30}) {
      CAPTURE(k);
      optimark::LayoutParameters p;
      p.stride = 2;
      p.refinement = 1.3;
      p.target_count = k;
      p.matrix_free_threshold = 250;
      p.row_cache_bytes = 300 * 8 * 3;
      check_search(dense, bands(dense, 300), p);  // 4 bands of 300, one of 100
    }
    // The built-in capture's regions (some above 10 markers, some not), K = 1: every count
    // is above the first cap (2K = 2 < the region count), so the capped factors are counted again.
    const optimark::SynthCapture builtin = optimark::synthesize_face();
    for (Index k : {1, 7, 20}) {
      CAPTURE(k);
      optimark::LayoutParameters p;
      p.target_count = k;
      p.matrix_free_threshold = 10;
      REQUIRE(builtin.regions.regions.size() > 2);
      check_search(builtin.capture, builtin.regions, p);
    }
  }

  TEST_CASE("the bisection keeps at most its bound of rows between clusterings") {
    const optimark::Capture face = optimark::synthesize_4d_face(2000, 40, 1);
    optimark::LayoutParameters p;
    p.stride = 1;
    p.target_count = 20;
    p.matrix_free_threshold = 1000;
    p.row_cache_bytes = 0;  // nothing kept: the peak is one clustering's rows, <= 2K (a count's cap)
    const auto none = optimark::LayoutOptimizer<>(p).run(face, optimark::RegionMap::single(face));
    CHECK(none.target.row_cache_peak_bytes <= std::size_t(2 * 20) * 2000 * sizeof(double));
    CHECK(none.target.row_cache_peak_bytes > 0);
    p.row_cache_bytes = std::size_t(256) << 20;  // everything kept: fewer rows computed, the same layout
    const auto all = optimark::LayoutOptimizer<>(p).run(face, optimark::RegionMap::single(face));
    CHECK(all.target.rows_computed < none.target.rows_computed);
    CHECK(all.refinement == none.refinement);
    REQUIRE(all.layout.size() == none.layout.size());
    for (std::size_t i = 0; i < all.layout.size(); ++i) CHECK(all.layout[i].name == none.layout[i].name);
  }
}

TEST_SUITE("matrix_free") {
  TEST_CASE("the layout JSON reports the bisection's rows and reads them back") {
    const optimark::Capture face = optimark::synthesize_4d_face(1200, 30, 2);
    optimark::LayoutParameters p;
    p.stride = 1;
    p.target_count = 8;
    p.matrix_free_threshold = 1000;
    p.row_cache_bytes = 12345;
    const auto result = optimark::LayoutOptimizer<>(p).run(face, optimark::RegionMap::single(face));
    const auto report = optimark::io::layout_report(result, face);
    const std::string text = optimark::io::layout_to_json(report).dump(2);
    const auto j = nlohmann::json::parse(text);
    CHECK(j["target"]["row_cache"]["rows_computed"] == result.target.rows_computed);
    CHECK(j["target"]["row_cache"]["limit_bytes"] == 12345);
    CHECK(j["target"]["row_cache"]["peak_bytes"] == result.target.row_cache_peak_bytes);
    const auto back = optimark::io::parse_layout_json(text);
    CHECK(back.target.rows_computed == result.target.rows_computed);
    CHECK(back.target.row_cache_limit_bytes == 12345);
    CHECK(back.target.row_cache_peak_bytes == result.target.row_cache_peak_bytes);
    CHECK(optimark::io::layout_to_json(back).dump(2) == text);  // read back and written again: the same text
    // A mistyped or negative count is refused with the file's id.
    nlohmann::json bad = j;
    bad["target"]["row_cache"]["peak_bytes"] = "many";
    CHECK_THROWS_WITH(optimark::io::parse_layout_json(bad.dump()), doctest::Contains("layout_json.shape"));
    bad["target"]["row_cache"]["peak_bytes"] = -1;
    CHECK_THROWS_WITH(optimark::io::parse_layout_json(bad.dump()), doctest::Contains("layout_json.shape"));
    // The exhaustive search (no region above the threshold) writes no row_cache.
    const optimark::Capture few = optimark::synthesize_4d_face(200, 30, 2);
    p.matrix_free_threshold = 4096;
    const auto small = optimark::LayoutOptimizer<>(p).run(few, optimark::RegionMap::single(few));
    CHECK(small.target.exhaustive);
    CHECK(nlohmann::json::parse(optimark::io::layout_to_json(optimark::io::layout_report(small, few)).dump())["target"]
              .count("row_cache") == 0);
  }
}
