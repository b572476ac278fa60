// Fitting a driving model (rig/driving_model.hpp) on a dense capture.
//
// Usage:
//   1. a dense capture and its layout's clusters (layout_clusters, or a layout JSON's);
//   2. RigFitParameters: the model ("influence", "linear", "sparse"), P, the blocks, the ridges;
//   3. DrivingModel rig = fit_driving_model(capture, clusters, plane, mesh_or_null, params);
//   4. drive it: drive(rig, performance_tracks(performance, rig.markers), frames).
//
// What it is fitted on (RigSample, rig_sample):
//   - frames: every `stride`-th capture frame (default 1: a rig uses all the motion it is
//     given) where every dense marker and every layout marker's source is present (listwise,
//     as method.md step 1); the first kept frame is the rest pose, as in the evaluation protocol;
//   - inputs x (size = [N, 3K], mm): each layout marker's displacement from the rest pose
//     (a mirrored twin's: its original's, reflected across the symmetry plane);
//   - the dense markers: every member of the layout's clusters (twins' reflected copies not
//     counted), in the capture's column order;
//   - vertices and their displacements y (size = [N, 3V], mm): the dense markers themselves;
//     or a mesh that corresponds to them one to one (the same count, each vertex within
//     `one_to_one_mm` (default 0.5) of the same-index dense marker at rest: a 4D scan's own
//     mesh); or any other mesh, onto which the dense displacements are interpolated as the
//     influence weights interpolate (rig/influence.hpp, WendlandC2 at the default radius, every
//     dense marker its own cluster: a partition of unity of the nearby dense markers).
//   - edges for the edge error (rig/edges.hpp): the mesh's, else each vertex's `neighbours`
//     (default 6) nearest at rest.
//
// The models:
//   - influence: the paper's weights as `optimark influence` computes them for these vertices
//     (influence_sources of the clusters, compute_influence with `influence` parameters),
//     W(3k + a, 3v + a) = w_k(v), c = 0. Nothing is fitted: its error is over every frame.
//   - linear: evaluate's ridge map (eval/linear_map.hpp's formula: centred least squares with
//     the intercept, lambda = ridge * trace(Xc^T Xc) / (3K)) from all 3K inputs to every vertex
//     coordinate; W dense.
//   - sparse: per vertex, forward selection of at most `max_markers` (default 8) layout
//     markers by training fit, then the same ridge on them (rig/fit_sparse.hpp), the same
//     lambda for every vertex; W has at most 9P entries per vertex.
// The ridge: the relative ridge of `ridges` (default 1e-6 ... 1e-1) with the least vertex
// squared error over a `folds`-block (default 5) cross-validation on contiguous blocks of the
// kept frames (the protocol's blocks: block b = rows [b N / k, (b + 1) N / k)); ties: the
// earlier candidate. The sparse model's candidates are scored on every ceil(V / cv_vertices)-th
// vertex (default cv_vertices = 1024: the search then costs a fraction of one fit at 35,709
// vertices). The held-out error the model reports is that cross-validation at the chosen
// ridge on every vertex (the ridge was chosen on the same blocks: a single scalar, so the
// optimism is small, but it is not a nested estimate). The final model is fitted on all frames.
//
// Determinism: the same inputs give the same model bit for bit, for any thread count (each
// vertex is fitted whole on one thread; Eigen's products run in their fixed order).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../support/parallel.hpp"
#include "../regions.hpp"
#include "../sample.hpp"
#include "../types.hpp"
#include "driving_model.hpp"
#include "edges.hpp"
#include "fit_sparse.hpp"
#include "influence.hpp"
#include "mesh.hpp"
#include "mirror.hpp"

namespace optimark {

struct RigFitParameters {
  /// "influence", "linear" or "sparse". default = "sparse".
  std::string model = "sparse";
  /// sparse: at most this many layout markers per vertex (>= 1). default = 8.
  Index max_markers = 8;
  /// Use every stride-th capture frame (>= 1). default = 1.
  Index stride = 1;
  /// Contiguous blocks of the ridge's cross-validation and of the held-out error (>= 2). default = 5.
  Index folds = 5;
  /// Relative ridge candidates (each >= 0, finite; see the top). default = 1e-6, 1e-5, ..., 1e-1.
  std::vector<double> ridges = {1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1};
  /// sparse: the ridge search scores every ceil(V / cv_vertices)-th vertex (>= 1). default = 1024.
  Index cv_vertices = 1024;
  /// Edges without a mesh: each vertex's this many nearest neighbours at rest (>= 1). default = 6.
  Index neighbours = 6;
  /// A mesh is the dense markers' own when each vertex is within this (mm) of the same-index
  /// marker at rest. default = 0.5.
  double one_to_one_mm = 0.5;
  /// influence: the weights' parameters (as `optimark influence`). default = its defaults.
  InfluenceParameters influence;
  /// Vertices fitted on this many threads (the model does not depend on it). default = 1.
  int threads = 1;
};

/// What a model is fitted to (see the top).
struct RigSample {
  std::vector<std::string> markers;  // size = [K]: layout markers (twins included)
  Eigen::MatrixXd marker_rest;       // size = [K, 3], mm: at the rest pose (twins: reflected)
  Eigen::MatrixXd x;                 // size = [N, 3K], mm
  Eigen::MatrixXd y;                 // size = [N, 3V], mm
  Eigen::MatrixXd rest;              // size = [V, 3], mm: the vertices at rest
  std::vector<Edge> edges;
  std::string edges_from;
  std::vector<Index> frames;         // size = [N]: kept capture frames; frames[0] = the rest pose
  std::vector<Index> dense;          // capture columns of the dense markers
  std::string vertices = "dense markers";
  /// Mesh vertices only: the interpolation of the dense markers onto them, size = [V, D]
  /// (empty for the dense markers or a one-to-one mesh).
  Eigen::SparseMatrix<double, Eigen::RowMajor> interpolation;
};

namespace detail {
inline void check_rig_parameters(const RigFitParameters& p) {
  if (p.model != "influence" && p.model != "linear" && p.model != "sparse")
    throw invalid_input("rig.model", "model must be influence, linear or sparse, got '" + p.model + "'");
  if (p.max_markers < 1)
    throw invalid_input("rig.max_markers", "--max-markers must be at least 1, got " + std::to_string(p.max_markers));
  require_stride(p.stride);
  if (p.folds < 2) throw invalid_input("rig.folds", "the ridge's cross-validation needs at least 2 blocks, got " + std::to_string(p.folds));
  if (p.ridges.empty()) throw invalid_input("rig.ridge", "no ridge candidate given");
  for (double r : p.ridges)
    if (!(r >= 0) || !std::isfinite(r))
      throw invalid_input("rig.ridge", "ridge candidates must be finite and >= 0, got " + std::to_string(r));
  if (p.cv_vertices < 1) throw invalid_input("rig.cv_vertices", "cv_vertices must be at least 1, got " + std::to_string(p.cv_vertices));
  if (p.neighbours < 1) throw invalid_input("rig.neighbours", "neighbours must be at least 1, got " + std::to_string(p.neighbours));
  if (!(p.one_to_one_mm >= 0)) throw invalid_input("rig.one_to_one", "one_to_one_mm must be >= 0");
}

/// Rows [b0, b1) removed.
inline Eigen::MatrixXd rig_rows_outside(const Eigen::MatrixXd& m, Index b0, Index b1) {
  Eigen::MatrixXd out(m.rows() - (b1 - b0), m.cols());
  if (b0 > 0) out.topRows(b0) = m.topRows(b0);
  if (b1 < m.rows()) out.bottomRows(m.rows() - b1) = m.bottomRows(m.rows() - b1);
  return out;
}

/// The ridge map of one training set for any ridge, through G = U diag(e) U^T:
/// B(lambda) = U diag(1 / (e + lambda)) U^T Xc^T Yc (the same map as fit_linear_map's solve).
struct RidgePath {
  Eigen::RowVectorXd mx, my;
  Eigen::MatrixXd u;       // [3K, 3K]
  Eigen::VectorXd eig;     // [3K], clamped at 0
  Eigen::MatrixXd e;       // U^T Xc^T Yc = (Xc U)^T Yc, [3K, q]
  double scale = 1;        // trace(G) / (3K) (1 when G = 0)

  RidgePath(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    mx = x.colwise().mean();
    my = y.colwise().mean();
    const Eigen::MatrixXd xc = x.rowwise() - mx;
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(x.cols(), x.cols());
    g.selfadjointView<Eigen::Lower>().rankUpdate(xc.transpose());
    g.triangularView<Eigen::StrictlyUpper>() = g.transpose();
    scale = g.trace() > 0 ? g.trace() / double(g.rows()) : 1.0;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(g);
    u = es.eigenvectors();
    eig = es.eigenvalues().cwiseMax(0.0);
    const Eigen::MatrixXd xu = xc * u;
    e.noalias() = xu.transpose() * (y.rowwise() - my);
  }
  Eigen::VectorXd inverse(double ridge) const {
    const double lambda = ridge * scale;
    Eigen::VectorXd s(eig.size());
    for (Index i = 0; i < eig.size(); ++i) s(i) = eig(i) + lambda > 0 ? 1.0 / (eig(i) + lambda) : 0.0;
    return s;
  }
  Eigen::MatrixXd coefficients(double ridge) const { return u * (inverse(ridge).asDiagonal() * e); }
  Eigen::MatrixXd predict(const Eigen::MatrixXd& xt, double ridge) const {
    const Eigen::MatrixXd a = ((xt.rowwise() - mx) * u) * inverse(ridge).asDiagonal();
    Eigen::MatrixXd est = a * e;
    est.rowwise() += my;
    return est;
  }
};

/// The sparse model on one training set: per vertex its markers and coefficients.
struct SparseFit {
  Eigen::RowVectorXd mx, my;                  // training means: [3K], [3|vertices|]
  std::vector<SparseSelection> vertex;        // per fitted vertex
  Eigen::RowVectorXd intercept;               // [3|vertices|]

  Eigen::MatrixXd predict(const Eigen::MatrixXd& xt) const {
    Eigen::MatrixXd est(xt.rows(), 3 * Index(vertex.size()));
    for (std::size_t v = 0; v < vertex.size(); ++v) {
      const SparseSelection& s = vertex[v];
      Eigen::MatrixXd block = Eigen::MatrixXd::Zero(xt.rows(), 3);
      for (std::size_t i = 0; i < s.markers.size(); ++i)
        block.noalias() += xt.middleCols(3 * s.markers[i], 3) * s.coefficients.middleRows(3 * Index(i), 3);
      est.middleCols(3 * Index(v), 3) = block.rowwise() + intercept.segment(3 * Index(v), 3);
    }
    return est;
  }
};

/// The sparse model fitted on rows `x` (size = [n, 3K]) and `y` (size = [n, 3V]) for the
/// vertices `which` (columns 3w .. 3w + 2 of y), relative ridge `ridge`, at most `p` markers.
inline SparseFit fit_sparse_vertices(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const std::vector<Index>& which,
                                     double ridge, Index p, int threads) {
  SparseFit f;
  f.mx = x.colwise().mean();
  const Eigen::MatrixXd xc = x.rowwise() - f.mx;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(x.cols(), x.cols());
  a.selfadjointView<Eigen::Lower>().rankUpdate(xc.transpose());
  a.triangularView<Eigen::StrictlyUpper>() = a.transpose();
  const double lambda = ridge * (a.trace() > 0 ? a.trace() / double(a.rows()) : 1.0);
  a.diagonal().array() += lambda;
  const Index w = Index(which.size());
  f.my.resize(3 * w);
  f.intercept.resize(3 * w);
  f.vertex.resize(std::size_t(w));
  // Vertices in chunks: each chunk's right-hand sides b = Xc^T yc in one product.
  const Index chunk = 256, chunks = (w + chunk - 1) / chunk;
  parallel_for(chunks, threads, [&](Index c) {
    const Index v0 = c * chunk, v1 = std::min(w, v0 + chunk);
    Eigen::MatrixXd yc(x.rows(), 3 * (v1 - v0));
    for (Index v = v0; v < v1; ++v) yc.middleCols(3 * (v - v0), 3) = y.middleCols(3 * which[std::size_t(v)], 3);
    const Eigen::RowVectorXd my = yc.colwise().mean();
    yc.rowwise() -= my;
    const Eigen::MatrixXd b = xc.transpose() * yc;
    for (Index v = v0; v < v1; ++v) {
      SparseSelection s = select_markers(a, b.middleCols(3 * (v - v0), 3), p);
      Eigen::RowVector3d c = my.segment(3 * (v - v0), 3);
      for (std::size_t i = 0; i < s.markers.size(); ++i)
        c -= f.mx.segment(3 * s.markers[i], 3) * s.coefficients.middleRows(3 * Index(i), 3);
      f.my.segment(3 * v, 3) = my.segment(3 * (v - v0), 3);
      f.intercept.segment(3 * v, 3) = c;
      f.vertex[std::size_t(v)] = std::move(s);
    }
  });
  return f;
}

inline std::vector<Index> block_boundaries(Index n, Index folds) {
  std::vector<Index> b;
  for (Index i = 0; i <= folds; ++i) b.push_back(i * n / folds);
  return b;
}

/// Columns 3w .. 3w + 2 of m for every w in `which`.
inline Eigen::MatrixXd vertex_columns(const Eigen::MatrixXd& m, const std::vector<Index>& which) {
  Eigen::MatrixXd out(m.rows(), 3 * Index(which.size()));
  for (std::size_t i = 0; i < which.size(); ++i) out.middleCols(3 * Index(i), 3) = m.middleCols(3 * which[i], 3);
  return out;
}
}  // namespace detail

/// What a model is fitted to (see the top): `capture` the dense capture, `clusters` its
/// layout's, `plane` the symmetry plane (needed for twins), `mesh` the vertices (nullptr: the
/// dense markers). Throws "rig.*" and the layout's "influence.*" errors, "region.too_few_frames"
/// (region "the rig's markers") when fewer than 2 frames are complete.
inline RigSample rig_sample(const Capture& capture, const std::vector<LayoutCluster>& clusters, const SymmetryPlane* plane,
                            const Mesh* mesh, const RigFitParameters& p) {
  detail::check_rig_parameters(p);
  validate_capture(capture);
  if (clusters.empty()) throw invalid_input("rig.empty", "the layout has no marker");
  const NameIndex index(capture.marker_names);
  RigSample s;
  std::vector<Index> source;
  std::vector<char> dense(std::size_t(capture.markers()), 0);
  for (const LayoutCluster& c : clusters) {
    for (const std::string& m : s.markers)
      if (m == c.marker) throw invalid_input("rig.duplicate_marker", "layout marker '" + c.marker + "' appears twice");
    s.markers.push_back(c.marker);
    const bool twin = !c.mirror_of.empty();
    if (twin && plane == nullptr)
      throw invalid_input("influence.no_plane", "layout marker '" + c.marker + "' mirrors '" + c.mirror_of +
                                                    "' but no symmetry plane is given (the layout JSON's \"mirror\")");
    const std::string& name = twin ? c.mirror_of : c.marker;
    const Index m = index.find(name);
    if (m < 0)
      throw invalid_input("influence.foreign_layout", "layout JSON from a different capture: layout marker '" + name +
                                                          "' is not in capture '" + capture.source + "'");
    source.push_back(m);
    if (!twin)
      for (const std::string& member : c.members) {
        const Index i = index.find(member);
        if (i < 0)
          throw invalid_input("influence.foreign_layout", "layout JSON from a different capture: marker '" + member +
                                                              "' (cluster of '" + c.marker + "') is not in the capture");
        dense[std::size_t(i)] = 1;
      }
  }
  ResolvedRegion used{"the rig's markers", {}};
  for (Index m = 0; m < capture.markers(); ++m)
    if (dense[std::size_t(m)]) s.dense.push_back(m);
  used.markers = s.dense;
  for (Index m : source)
    if (!dense[std::size_t(m)]) used.markers.push_back(m);
  s.frames = select_frames(capture, used, p.stride).frames;
  const Index n = Index(s.frames.size()), k = Index(s.markers.size()), d = Index(s.dense.size());
  if (p.model != "influence" && n < 2 * p.folds)
    throw invalid_input("rig.too_few_frames", std::to_string(n) + " usable frame(s) (stride " + std::to_string(p.stride) +
                                                  ", frames with a missing marker dropped) for " + std::to_string(p.folds) +
                                                  " blocks; at least " + std::to_string(2 * p.folds) + " are needed");
  const Index t0 = s.frames.front();
  const Eigen::Matrix3d reflect =
      plane ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() - 2 * plane->normal * plane->normal.transpose())
            : Eigen::Matrix3d::Identity();
  s.x.resize(n, 3 * k);
  s.marker_rest.resize(k, 3);
  for (Index j = 0; j < k; ++j) {
    const bool twin = !clusters[std::size_t(j)].mirror_of.empty();
    const Eigen::Vector3d r0 = capture.point(t0, source[std::size_t(j)]);
    s.marker_rest.row(j) = (twin ? plane->reflect(r0) : r0).transpose();
    for (Index i = 0; i < n; ++i) {
      const Eigen::Vector3d dv = capture.point(s.frames[std::size_t(i)], source[std::size_t(j)]) - r0;
      s.x.block<1, 3>(i, 3 * j) = (twin ? Eigen::Vector3d(reflect * dv) : dv).transpose();
    }
  }
  Eigen::MatrixXd dense_rest(d, 3), dense_y(n, 3 * d);
  for (Index j = 0; j < d; ++j) {
    dense_rest.row(j) = capture.point(t0, s.dense[std::size_t(j)]).transpose();
    for (Index a = 0; a < 3; ++a)
      for (Index i = 0; i < n; ++i)
        dense_y(i, 3 * j + a) = capture.positions(s.frames[std::size_t(i)], 3 * s.dense[std::size_t(j)] + a) - dense_rest(j, a);
  }
  if (mesh == nullptr) {
    s.rest = std::move(dense_rest);
    s.y = std::move(dense_y);
  } else {
    validate_mesh(*mesh);
    bool one_to_one = mesh->vertex_count() == d;
    for (Index v = 0; one_to_one && v < d; ++v)
      one_to_one = (mesh->vertices.row(v) - dense_rest.row(v)).norm() <= p.one_to_one_mm;
    s.rest = mesh->vertices;
    if (one_to_one) {
      s.vertices = "mesh (one to one)";
      s.y = std::move(dense_y);
    } else {
      s.vertices = "mesh (interpolated)";
      InfluenceSources own;  // every dense marker its own cluster: the weights interpolate
      own.positions = dense_rest;
      for (Index j = 0; j < d; ++j) {
        own.layout.push_back(capture.marker_names[std::size_t(s.dense[std::size_t(j)])]);
        own.owner.push_back(j);
        own.names.push_back(own.layout.back());
        own.reflected.push_back(false);
      }
      s.interpolation = compute_influence(own, mesh->vertices).weights;
      s.y.resize(n, 3 * mesh->vertex_count());
      for (Index a = 0; a < 3; ++a) {
        Eigen::MatrixXd ya(n, d);
        for (Index j = 0; j < d; ++j) ya.col(j) = dense_y.col(3 * j + a);
        const Eigen::MatrixXd ym = ya * s.interpolation.transpose();
        for (Index v = 0; v < ym.cols(); ++v) s.y.col(3 * v + a) = ym.col(v);
      }
    }
  }
  if (mesh != nullptr && !mesh->faces.empty()) {
    s.edges = mesh_edges(*mesh);
    s.edges_from = "mesh";
  } else {
    s.edges = neighbour_edges(s.rest, p.neighbours);
    s.edges_from = "k nearest neighbours at rest (k = " + std::to_string(p.neighbours) + ")";
  }
  return s;
}

/// The model `p.model` fitted on `s` (see the top). `influence` (model "influence" only): the
/// weights for s's vertices, over s.markers in that order.
inline DrivingModel fit_driving_model(const RigSample& s, const RigFitParameters& p,
                                      const InfluenceWeights* influence = nullptr) {
  detail::check_rig_parameters(p);
  const Index n = s.x.rows(), v = s.rest.rows(), k = Index(s.markers.size());
  if (s.y.rows() != n || s.y.cols() != 3 * v || s.x.cols() != 3 * k)
    throw invalid_input("rig.size", "x [" + std::to_string(s.x.rows()) + ", " + std::to_string(s.x.cols()) + "], y [" +
                                        std::to_string(s.y.rows()) + ", " + std::to_string(s.y.cols()) + "] for " +
                                        std::to_string(k) + " markers and " + std::to_string(v) + " vertices");
  DrivingModel m;
  m.model = p.model;
  m.markers = s.markers;
  m.marker_rest = s.marker_rest;
  m.rest = s.rest;
  m.fit.frames = s.frames;
  m.fit.stride = p.stride;
  m.fit.dense_markers = Index(s.dense.size());
  m.fit.vertices = s.vertices;
  m.fit.edges = Index(s.edges.size());
  m.fit.edges_from = s.edges_from;
  const double vertex_count = double(v);
  const auto rmse = [&](double sse, double rows) { return rows > 0 && vertex_count > 0 ? std::sqrt(sse / (rows * vertex_count)) : 0.0; };
  const auto edge_rmse_of = [&](double sse, double rows) {
    return rows > 0 && !s.edges.empty() ? std::sqrt(sse / (rows * double(s.edges.size()))) : std::numeric_limits<double>::quiet_NaN();
  };

  if (p.model == "influence") {
    if (influence == nullptr) throw invalid_input("rig.influence", "the influence model needs the influence weights");
    if (influence->markers != s.markers)
      throw invalid_input("rig.influence", "the influence weights' markers are not the rig's, in its order");
    DrivingModel w = influence_driving_model(*influence, s.rest);
    m.offset = w.offset;
    m.weights = std::move(w.weights);
    const Eigen::MatrixXd est = m.displacements(s.x);
    m.fit.rmse_mm = rmse((est - s.y).squaredNorm(), double(n));
    m.fit.edge_rmse_mm = edge_rmse_of(edge_squared_error(s.y, est, s.edges), double(n));
    return m;
  }
  if (n < 2 * p.folds)
    throw invalid_input("rig.too_few_frames", std::to_string(n) + " frame(s) for " + std::to_string(p.folds) +
                                                  " blocks; at least " + std::to_string(2 * p.folds) + " are needed");
  m.fit.folds = p.folds;
  m.fit.ridge_candidates = p.ridges;
  const std::vector<Index> blocks = detail::block_boundaries(n, p.folds);
  const Index r = Index(p.ridges.size());
  std::vector<double> sse(std::size_t(r), 0.0);
  Index best = 0;
  double held = 0, held_edges = 0;
  std::vector<Index> all(static_cast<std::size_t>(v));
  for (Index i = 0; i < v; ++i) all[std::size_t(i)] = i;

  if (p.model == "linear") {
    // One eigendecomposition per block serves every ridge; the edge error is kept for each.
    std::vector<double> edge_sse(std::size_t(r), 0.0);
    for (Index b = 0; b < p.folds; ++b) {
      const Index b0 = blocks[std::size_t(b)], b1 = blocks[std::size_t(b + 1)];
      const detail::RidgePath path(detail::rig_rows_outside(s.x, b0, b1), detail::rig_rows_outside(s.y, b0, b1));
      const Eigen::MatrixXd xt = s.x.middleRows(b0, b1 - b0);
      const auto yt = s.y.middleRows(b0, b1 - b0);
      for (Index c = 0; c < r; ++c) {
        const Eigen::MatrixXd est = path.predict(xt, p.ridges[std::size_t(c)]);
        sse[std::size_t(c)] += (est - yt).squaredNorm();
        edge_sse[std::size_t(c)] += edge_squared_error(yt, est, s.edges);
      }
    }
    for (Index c = 1; c < r; ++c)
      if (sse[std::size_t(c)] < sse[std::size_t(best)]) best = c;
    held = sse[std::size_t(best)];
    held_edges = edge_sse[std::size_t(best)];
    for (double e : sse) m.fit.ridge_rmse_mm.push_back(rmse(e, double(n)));
    m.ridge = p.ridges[std::size_t(best)];
    const detail::RidgePath path(s.x, s.y);
    const Eigen::MatrixXd coef = path.coefficients(m.ridge);
    m.offset = path.my - path.mx * coef;
    m.weights = coef.sparseView(0.0, 0.0);  // every entry but exact zeros
    m.weights.makeCompressed();
  } else {
    m.max_markers = p.max_markers;
    // The ridge search on a subset of the vertices (every step-th).
    const Index step = std::max<Index>(1, (v + p.cv_vertices - 1) / p.cv_vertices);
    std::vector<Index> subset;
    for (Index i = 0; i < v; i += step) subset.push_back(i);
    const double subset_count = double(subset.size());
    if (r > 1) {
      for (Index b = 0; b < p.folds; ++b) {
        const Index b0 = blocks[std::size_t(b)], b1 = blocks[std::size_t(b + 1)];
        const Eigen::MatrixXd xr = detail::rig_rows_outside(s.x, b0, b1);
        const Eigen::MatrixXd yr = detail::vertex_columns(detail::rig_rows_outside(s.y, b0, b1), subset);
        const Eigen::MatrixXd yt = detail::vertex_columns(s.y.middleRows(b0, b1 - b0), subset);
        const Eigen::MatrixXd xt = s.x.middleRows(b0, b1 - b0);
        std::vector<Index> local(subset.size());
        for (std::size_t i = 0; i < subset.size(); ++i) local[i] = Index(i);
        for (Index c = 0; c < r; ++c) {
          const detail::SparseFit f =
              detail::fit_sparse_vertices(xr, yr, local, p.ridges[std::size_t(c)], p.max_markers, p.threads);
          sse[std::size_t(c)] += (f.predict(xt) - yt).squaredNorm();
        }
      }
      for (Index c = 1; c < r; ++c)
        if (sse[std::size_t(c)] < sse[std::size_t(best)]) best = c;
    }
    for (double e : sse)
      m.fit.ridge_rmse_mm.push_back(r > 1 ? std::sqrt(e / (double(n) * subset_count)) : std::numeric_limits<double>::quiet_NaN());
    m.ridge = p.ridges[std::size_t(best)];
    for (Index b = 0; b < p.folds; ++b) {  // the held-out error at that ridge, every vertex
      const Index b0 = blocks[std::size_t(b)], b1 = blocks[std::size_t(b + 1)];
      const detail::SparseFit f = detail::fit_sparse_vertices(detail::rig_rows_outside(s.x, b0, b1),
                                                              detail::rig_rows_outside(s.y, b0, b1), all, m.ridge,
                                                              p.max_markers, p.threads);
      const Eigen::MatrixXd est = f.predict(s.x.middleRows(b0, b1 - b0));
      const auto yt = s.y.middleRows(b0, b1 - b0);
      held += (est - yt).squaredNorm();
      held_edges += edge_squared_error(yt, est, s.edges);
    }
    const detail::SparseFit f = detail::fit_sparse_vertices(s.x, s.y, all, m.ridge, p.max_markers, p.threads);
    m.offset = f.intercept;
    std::vector<Eigen::Triplet<double>> t;
    for (Index i = 0; i < v; ++i) {
      const SparseSelection& sel = f.vertex[std::size_t(i)];
      for (std::size_t j = 0; j < sel.markers.size(); ++j)
        for (Index a = 0; a < 3; ++a)
          for (Index b = 0; b < 3; ++b)
            t.emplace_back(3 * sel.markers[j] + a, 3 * i + b, sel.coefficients(3 * Index(j) + a, b));
    }
    m.weights.resize(3 * k, 3 * v);
    m.weights.setFromTriplets(t.begin(), t.end());
    m.weights.prune(0.0, 0.0);
  }
  m.fit.rmse_mm = rmse(held, double(n));
  m.fit.edge_rmse_mm = edge_rmse_of(held_edges, double(n));
  return m;
}

/// The model `p.model` fitted on `capture` (see the top): rig_sample, then fit_driving_model
/// (with the influence weights computed for the vertices when the model is "influence").
inline DrivingModel fit_driving_model(const Capture& capture, const std::vector<LayoutCluster>& clusters,
                                      const SymmetryPlane* plane, const Mesh* mesh, const RigFitParameters& p = {}) {
  const RigSample s = rig_sample(capture, clusters, plane, mesh, p);
  DrivingModel m;
  if (p.model == "influence") {
    const InfluenceSources sources = influence_sources(capture, clusters, plane);
    const InfluenceWeights w = compute_influence(sources, s.rest, p.influence);
    m = fit_driving_model(s, p, &w);
  } else {
    m = fit_driving_model(s, p);
  }
  m.fit.source = capture.source;
  m.fit.capture_frames = capture.frames();
  return m;
}

}  // namespace optimark
