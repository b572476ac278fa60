// Region of main influence (method.md "Region of main influence and driving a mesh"; the
// paper's section 4.2 and figure 11): per-vertex weights over the layout markers, derived from
// the clusters.
//
// The rule. Every dense marker s carries its cluster, i.e. the layout marker k(s) that
// represents it. A vertex v (a mesh vertex, or any point: the dense markers themselves) takes
//     a_k(v) = sum over dense markers s with k(s) = k of  phi(|v - x_s|, h)
// where x_s is s's rest position (mm), h the radius (mm) and phi a fall-off kernel with
// phi >= 0 and phi = 0 beyond h. So influence extends across cluster and region borders
// wherever a neighbouring cluster's dense markers are within h. The weights are
//     w_k(v) = a_k(v) / sum_j a_j(v)            (non-negative, partition of unity),
// optionally limited to the `max_influences` largest (ties: the lower layout index) and
// renormalised.
//
// Policies (documented, tested):
//   - Radius: default = 2 x the median nearest-neighbour distance of the dense markers' rest
//     positions (the capture's own markers, not mirrored copies).
//   - No dense marker within the radius (sum_j a_j(v) = 0): the cluster of the nearest dense
//     marker gets weight 1 (ties: the lower dense index). InfluenceWeights::fallback counts them.
//   - Mirrored twins (a layout marker with mirror_of): its cluster is the mirror image of its
//     original's cluster, i.e. the original's dense markers reflected across the symmetry
//     plane; they are extra dense markers carrying the twin. Midline dense markers reflect onto
//     themselves (nearly), so the midline shares original and twin about equally.
//
// The fall-off kernel is a template parameter (WendlandC2 by default, Gaussian, or your own):
//   struct Kernel {
//     static constexpr const char* name;
//     double operator()(double distance_mm, double radius_mm) const;  // >= 0; 0 for d >= h
//   };
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <unordered_set>
#include <vector>

#include "../errors.hpp"
#include "../layout.hpp"
#include "mirror.hpp"
#include "neighbours.hpp"
#include "../types.hpp"

namespace optimark {

// ---- fall-off kernels ------------------------------------------------------------------------

/// Wendland's C2 function (compact support, smooth): phi = (1 - q)^4 (4q + 1), q = d / h < 1.
/// phi(0) = 1, phi(h/2) = 0.1875.
struct WendlandC2 {
  static constexpr const char* name = "wendland-c2";
  double operator()(double distance, double radius) const {
    const double q = distance / radius;
    if (q >= 1) return 0.0;
    const double a = 1 - q;
    return a * a * a * a * (4 * q + 1);
  }
};

/// A Gaussian truncated at the radius: phi = exp(-q^2 / (2 s^2)), q = d / h < 1, s = sigma
/// as a fraction of the radius (default = 1/3: 3 sigma at the radius).
struct Gaussian {
  static constexpr const char* name = "gaussian";
  double sigma_fraction = 1.0 / 3.0;
  double operator()(double distance, double radius) const {
    const double q = distance / radius;
    if (q >= 1) return 0.0;
    return std::exp(-q * q / (2 * sigma_fraction * sigma_fraction));
  }
};

/// True when K is a fall-off kernel: `double operator()(double, double) const` and a name.
template <typename K, typename = void>
struct is_falloff_kernel : std::false_type {};
template <typename K>
struct is_falloff_kernel<
    K, std::enable_if_t<std::is_convertible<decltype(std::declval<const K&>()(0.0, 1.0)), double>::value &&
                        std::is_convertible<decltype(K::name), const char*>::value>> : std::true_type {};

// ---- the clusters of a layout, as names -------------------------------------------------------

/// One layout marker and the dense markers of its cluster, by name.
struct LayoutCluster {
  std::string marker;                // the layout marker (representative, or mirrored twin)
  std::string region;
  std::vector<std::string> members;  // dense markers of the cluster (the representative included);
                                     // for a twin: its original's members (reflected on use)
  Index rest_frame = 0;              // the region's rest frame t_0 (capture frame)
  std::string mirror_of;             // the original's name for a mirrored twin, else empty
};

/// The clusters of a computed layout (and of its mirrored twins, if any), in layout order then
/// twin order.
inline std::vector<LayoutCluster> layout_clusters(const LayoutResult& result,
                                                  const std::vector<MirroredMarker>& twins = {}) {
  std::vector<LayoutCluster> out;
  for (const RegionLayout& r : result.regions)
    for (const Cluster& c : r.clustering.clusters) {
      LayoutCluster lc{r.markers[std::size_t(c.representative)], r.name, {}, r.rest_frame, ""};
      for (Index m : c.members) lc.members.push_back(r.markers[std::size_t(m)]);
      out.push_back(std::move(lc));
    }
  const std::size_t originals = out.size();
  for (const MirroredMarker& t : twins) {
    std::size_t k = 0;
    while (k < originals && out[k].marker != t.mirror_of) ++k;
    if (k == originals)
      throw invalid_input("influence.mirror_of", "twin '" + t.name + "' mirrors '" + t.mirror_of +
                                                     "', which is not a layout marker");
    LayoutCluster lc = out[k];
    lc.marker = t.name;
    lc.mirror_of = t.mirror_of;
    out.push_back(std::move(lc));
  }
  return out;
}

// ---- dense markers carrying influence ----------------------------------------------------------

/// The dense markers that carry influence.
struct InfluenceSources {
  std::vector<std::string> layout;   // size = [K]: layout marker names; weight column k
  Eigen::MatrixXd positions;         // size = [D, 3], mm: dense marker rest positions
  std::vector<Index> owner;          // size = [D]: the layout marker (column) of its cluster
  std::vector<std::string> names;    // size = [D]: dense marker names
  std::vector<bool> reflected;       // size = [D]: a mirrored copy (a twin's cluster)

  Index size() const { return positions.rows(); }
};

/// Sources from `clusters` and the capture they were computed from: each member's position at
/// its cluster's rest frame; twins' members reflected across `plane` (needed when a cluster
/// has mirror_of). Throws "influence.foreign_layout" ("layout JSON from a different capture")
/// when a marker is not in the capture or a rest frame is beyond its end, and
/// "influence.missing_rest" when a member is missing at its rest frame.
inline InfluenceSources influence_sources(const Capture& capture, const std::vector<LayoutCluster>& clusters,
                                          const SymmetryPlane* plane = nullptr) {
  if (clusters.empty()) throw invalid_input("influence.empty", "the layout has no marker");
  InfluenceSources s;
  std::vector<Eigen::Vector3d> pos;
  const auto foreign = [&](const std::string& what) {
    return invalid_input("influence.foreign_layout",
                         "layout JSON from a different capture: " + what + " (capture '" + capture.source + "', " +
                             std::to_string(capture.markers()) + " markers, " + std::to_string(capture.frames()) +
                             " frames)");
  };
  const NameIndex index(capture.marker_names);
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    const LayoutCluster& c = clusters[k];
    for (std::size_t j = 0; j < k; ++j)
      if (clusters[j].marker == c.marker)
        throw invalid_input("influence.duplicate_marker", "layout marker '" + c.marker + "' appears twice");
    s.layout.push_back(c.marker);
    if (c.rest_frame < 0 || c.rest_frame >= capture.frames())
      throw foreign("rest frame " + std::to_string(c.rest_frame) + " of '" + c.marker + "' is beyond the capture");
    const bool twin = !c.mirror_of.empty();
    if (twin && plane == nullptr)
      throw invalid_input("influence.no_plane", "layout marker '" + c.marker + "' mirrors '" + c.mirror_of +
                                                    "' but no symmetry plane is given (the layout JSON's \"mirror\")");
    if (!twin && index.find(c.marker) < 0) throw foreign("layout marker '" + c.marker + "' is not in the capture");
    for (const std::string& m : c.members) {
      const Index i = index.find(m);
      if (i < 0) throw foreign("marker '" + m + "' (cluster of '" + c.marker + "') is not in the capture");
      if (!capture.present(c.rest_frame, i))
        throw invalid_input("influence.missing_rest", "dense marker '" + m + "' is missing at its rest frame " +
                                                          std::to_string(c.rest_frame));
      const Eigen::Vector3d p = capture.point(c.rest_frame, i);
      pos.push_back(twin ? plane->reflect(p) : p);
      s.owner.push_back(Index(k));
      s.names.push_back(m);
      s.reflected.push_back(twin);
    }
  }
  s.positions.resize(Index(pos.size()), 3);
  for (std::size_t i = 0; i < pos.size(); ++i) s.positions.row(Index(i)) = pos[i].transpose();
  return s;
}

namespace detail {
/// Above this many points (default radius) or vertex x dense-marker pairs (weights), the
/// influence searches neighbours through a k-d tree (rig/neighbours.hpp) instead of every
/// pair; same results (the tree only proposes candidates). At 35,709 dense markers every pair
/// is 1.3e9 distances per call, about 5 s; below the thresholds nothing changes.
constexpr Index influence_tree_points = 2048;
constexpr double influence_tree_pairs = 4194304.0;
}  // namespace detail

/// The default radius: 2 x the median nearest-neighbour distance of the rows of `points`
/// (size = [D, 3], mm; D >= 2). Coincident points count (distance 0).
/// Above `tree_points` points the nearest neighbours come through a k-d tree (the same result).
template <typename Derived>
double default_influence_radius(const Eigen::MatrixBase<Derived>& points,
                                Index tree_points = detail::influence_tree_points) {
  const Index d = points.rows();
  if (d < 2)
    throw invalid_input("influence.radius", "the default radius needs at least 2 dense markers, got " +
                                                std::to_string(d) + "; give the radius");
  std::vector<double> nn(std::size_t(d), std::numeric_limits<double>::infinity());
  // Above tree_points the tree proposes the candidates (else every point is one); the distances
  // are this loop's own, so the minimum is the same.
  const bool tree = PointIndex::has_tree() && d > tree_points;
  const Eigen::MatrixXd p = tree ? Eigen::MatrixXd(points.template cast<double>()) : Eigen::MatrixXd();
  const std::unique_ptr<PointIndex> index = tree ? std::make_unique<PointIndex>(p) : nullptr;
  std::vector<Index> every;
  if (!tree)
    for (Index j = 0; j < d; ++j) every.push_back(j);
  std::vector<Index> proposed;
  for (Index i = 0; i < d; ++i) {
    if (tree) proposed = index->candidates(p.row(i).transpose(), index->nearest_other_bound(i));
    for (Index j : tree ? proposed : every)
      if (i != j) nn[std::size_t(i)] = std::min(nn[std::size_t(i)], (points.row(i) - points.row(j)).norm());
  }
  std::sort(nn.begin(), nn.end());
  const std::size_t h = nn.size() / 2;
  const double median = nn.size() % 2 ? nn[h] : (nn[h - 1] + nn[h]) / 2;
  return 2 * median;
}

/// The default radius of `sources`: over the capture's own dense markers (not mirrored copies),
/// each counted once.
inline double default_influence_radius(const InfluenceSources& s) {
  std::vector<Index> rows;
  std::unordered_set<std::string> seen;  // a hash set: a list searched per marker was O(M^2), minutes at 35,709 markers
  for (Index i = 0; i < s.size(); ++i)
    if (!s.reflected[std::size_t(i)] && seen.insert(s.names[std::size_t(i)]).second) rows.push_back(i);
  Eigen::MatrixXd p(Index(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i) p.row(Index(i)) = s.positions.row(rows[i]);
  return default_influence_radius(p);
}

// ---- weights ---------------------------------------------------------------------------------

struct InfluenceParameters {
  /// Fall-off radius h (mm), > 0; default = 0: 2 x the median nearest-neighbour distance of
  /// the dense markers.
  double radius_mm = 0;
  /// Keep at most this many influences per vertex (e.g. 4 or 8, as rigs need), renormalised;
  /// default = 0: all.
  Index max_influences = 0;
  /// Above this many vertex x dense-marker pairs the sources within the radius are found
  /// through a k-d tree (rig/neighbours.hpp; the same weights); < 0 = never. default = 2^22.
  double tree_pairs = detail::influence_tree_pairs;
};

/// Per-vertex weights over the layout markers.
struct InfluenceWeights {
  std::vector<std::string> markers;                      // size = [K]: column k's layout marker
  Eigen::SparseMatrix<double, Eigen::RowMajor> weights;  // size = [V, K], rows sum to 1, >= 0
  double radius_mm = 0;                                  // the radius used
  std::string kernel;                                    // the kernel's name
  Index max_influences = 0;                              // 0 = all
  Index fallback = 0;  // vertices with no dense marker within the radius (nearest-cluster rule)

  Index vertices() const { return weights.rows(); }
  /// The layout marker (column) with the largest weight of vertex v (ties: the lower column).
  Index main_influence(Index v) const {
    Index best = -1;
    double w = -1;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(weights, v); it; ++it)
      if (it.value() > w || (it.value() == w && it.col() < best)) {
        w = it.value();
        best = it.col();
      }
    return best;
  }
};

/// Computes influence weights (the rule at the top of this header) for the vertices of a mesh
/// or any points.
template <typename Kernel = WendlandC2>
class InfluenceModel {
  static_assert(is_falloff_kernel<Kernel>::value,
                "InfluenceModel: the kernel must offer `double operator()(double distance_mm, double radius_mm) "
                "const` and `static constexpr const char* name` (see WendlandC2)");

 public:
  explicit InfluenceModel(InfluenceParameters parameters = {}, Kernel kernel = {})
      : parameters_(parameters), kernel_(std::move(kernel)) {
    if (!(parameters_.radius_mm >= 0) || !std::isfinite(parameters_.radius_mm))
      throw invalid_input("influence.radius", "radius must be a positive number of mm (or 0 for the default), got " +
                                                  std::to_string(parameters_.radius_mm));
    if (parameters_.max_influences < 0)
      throw invalid_input("influence.max_influences", "max influences must be positive (or 0 for all), got " +
                                                          std::to_string(parameters_.max_influences));
  }

  const InfluenceParameters& parameters() const { return parameters_; }
  const Kernel& kernel() const { return kernel_; }
  Kernel& kernel() { return kernel_; }

  /// Weights of `vertices` (size = [V, 3], mm) over the layout markers of `sources`.
  template <typename Derived>
  InfluenceWeights compute(const InfluenceSources& sources, const Eigen::MatrixBase<Derived>& vertices) const {
    if (vertices.cols() != 3)
      throw invalid_input("influence.vertices", "vertices must be [V, 3], got [" + std::to_string(vertices.rows()) +
                                                    ", " + std::to_string(vertices.cols()) + "]");
    const Index d = sources.size(), k = Index(sources.layout.size()), v = vertices.rows();
    if (d == 0) throw invalid_input("influence.empty", "no dense marker carries influence");
    OPTIMARK_ASSERT(Index(sources.owner.size()) == d);
    InfluenceWeights out;
    out.markers = sources.layout;
    out.kernel = Kernel::name;
    out.max_influences = parameters_.max_influences;
    out.radius_mm = parameters_.radius_mm > 0 ? parameters_.radius_mm : default_influence_radius(sources);
    const double h = out.radius_mm;
    if (!(h > 0))
      throw invalid_input("influence.radius", "the radius is " + std::to_string(h) +
                                                  " mm (the dense markers coincide); give a positive radius");
    std::vector<Eigen::Triplet<double>> triplets;
    std::vector<double> acc(static_cast<std::size_t>(k));
    std::vector<std::pair<double, Index>> row;
    // Dense inputs: only the sources within the radius contribute (phi = 0 beyond it, checked
    // here on a probe since far pairs are then never evaluated), found through a k-d tree; in
    // index order, as the loop over every source, so the sums are the same to the bit.
    const bool tree = PointIndex::has_tree() && parameters_.tree_pairs >= 0 && double(v) * double(d) > parameters_.tree_pairs;
    std::unique_ptr<PointIndex> index;
    if (tree) {
      for (double far : {1.0, 1.5, 2.0, 10.0})
        if (kernel_(far * h, h) != 0)
          throw invalid_input("influence.kernel", std::string("kernel '") + Kernel::name +
                                                      "' is non-zero beyond the radius (distance " +
                                                      std::to_string(far * h) + " mm, radius " + std::to_string(h) + " mm)");
      index = std::make_unique<PointIndex>(sources.positions);
    }
    std::vector<Index> all_sources;
    if (!tree)
      for (Index s = 0; s < d; ++s) all_sources.push_back(s);
    for (Index i = 0; i < v; ++i) {
      std::fill(acc.begin(), acc.end(), 0.0);
      double total = 0, nearest = std::numeric_limits<double>::infinity();
      Index nearest_source = 0;
      const std::vector<Index> near =
          tree ? index->candidates(vertices.row(i).template cast<double>().transpose(), h) : std::vector<Index>();
      for (Index s : tree ? near : all_sources) {
        const double dist = (vertices.row(i).template cast<double>() - sources.positions.row(s)).norm();
        if (dist < nearest) {
          nearest = dist;
          nearest_source = s;
        }
        const double phi = kernel_(dist, h);
        if (!(phi >= 0) || !std::isfinite(phi))
          throw invalid_input("influence.kernel", std::string("kernel '") + Kernel::name + "' returned " +
                                                      std::to_string(phi) + " at distance " + std::to_string(dist) +
                                                      " mm; weights must be non-negative and finite");
        if (phi > 0 && dist >= h)
          throw invalid_input("influence.kernel", std::string("kernel '") + Kernel::name +
                                                      "' is non-zero beyond the radius (distance " +
                                                      std::to_string(dist) + " mm, radius " + std::to_string(h) + " mm)");
        acc[std::size_t(sources.owner[std::size_t(s)])] += phi;
        total += phi;
      }
      row.clear();
      if (!(total > 0) && tree) {  // no source within the radius: the nearest of them all
        nearest = std::numeric_limits<double>::infinity();
        for (Index s = 0; s < d; ++s) {
          const double dist = (vertices.row(i).template cast<double>() - sources.positions.row(s)).norm();
          if (dist < nearest) {
            nearest = dist;
            nearest_source = s;
          }
        }
      }
      if (!(total > 0)) {
        row.emplace_back(1.0, sources.owner[std::size_t(nearest_source)]);
        ++out.fallback;
      } else {
        for (Index j = 0; j < k; ++j)
          if (acc[std::size_t(j)] > 0) row.emplace_back(acc[std::size_t(j)] / total, j);
      }
      if (parameters_.max_influences > 0 && Index(row.size()) > parameters_.max_influences) {
        std::stable_sort(row.begin(), row.end(), [](const auto& a, const auto& b) {
          return a.first > b.first || (a.first == b.first && a.second < b.second);
        });
        row.resize(std::size_t(parameters_.max_influences));
        double kept = 0;
        for (const auto& e : row) kept += e.first;
        for (auto& e : row) e.first /= kept;
      }
      for (const auto& e : row) triplets.emplace_back(i, e.second, e.first);
    }
    out.weights.resize(v, k);
    out.weights.setFromTriplets(triplets.begin(), triplets.end());
    return out;
  }

 private:
  InfluenceParameters parameters_;
  Kernel kernel_;
};

/// Influence weights with kernel `Kernel` (default WendlandC2); see InfluenceModel.
template <typename Kernel = WendlandC2, typename Derived>
InfluenceWeights compute_influence(const InfluenceSources& sources, const Eigen::MatrixBase<Derived>& vertices,
                                   const InfluenceParameters& parameters = {}, Kernel kernel = {}) {
  return InfluenceModel<Kernel>(parameters, std::move(kernel)).compute(sources, vertices);
}

}  // namespace optimark
