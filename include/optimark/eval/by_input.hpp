// Leave-one-capture-out: a layout chosen on some captures, judged on a capture it has not seen.
//
// A studio wears one layout for a whole cast or a season of takes. Each capture (a file: one
// actor, one take) is prepared on its own, as evaluate prepares one capture (protocol.hpp,
// steps 1-2): its own gap filling and stabilisation (the caller's, io/preprocess.hpp), every
// `stride`-th frame, frames with a missing evaluated marker dropped, and its own rest frame,
// its first kept frame. What the methods and the protocol need of it is InputStatistics: the
// evaluated markers and regions, its rest pose and its kept frames' displacements from that
// rest pose, [N_c, 3M]. Every method works on the displacements (the dense form's correlation
// and covariances are functions of them, the frame space form holds them), so this is the
// whole of what a capture contributes; its size is O(N_c M), the size of its kept frames.
//
// Pooling (pool_inputs) stacks the captures' displacement rows in the order given: exact, and
// the same bytes whatever order the per-capture work finished in. prepare_by_input makes the
// pooled rows an EvaluationData whose blocks are the captures: block c is capture c's rows,
// so training_data(d, c) is every other capture, a nested evaluation (nested.hpp) holds out
// one whole capture per fold, and rmse_mm_nested_per_block is the held-out RMSE per capture.
// The positions the methods see (the seed method's capture, the rest pose of farthest, the
// influence weights and the spacing rule) are the first capture's rest pose plus each
// capture's displacements: one stencil, laid on the first capture's face.
//
// Where M is large (a dense mesh: 3M >> N_c), low_rank() keeps each capture's best rank-r
// approximation as two factors, and reports the share of the displacements' sum of squares it
// keeps (variance_kept); pooling multiplies them out. A rank at or above N_c keeps D exactly.
//
// Serialised form (InputStatistics::serialize): the line "optimark-input-statistics 1", then
// little-endian fields: u64 counts, length-prefixed strings, IEEE doubles bit for bit. Exact and
// platform-independent, so a worker's result is the bytes the client would have computed.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../regions.hpp"
#include "../sample.hpp"
#include "../types.hpp"
#include "protocol.hpp"

namespace optimark {

/// One capture's share of a leave-one-capture-out evaluation (see the top).
struct InputStatistics {
  std::string source;                // the file (or a name), as messages and the JSON show it
  double frame_rate = 60;            // Hz
  Index frames_read = 0;             // frames in the capture
  Index sampled_frames = 0;          // every stride-th frame, before frames with a gap were dropped
  std::vector<std::string> markers;  // size = [M]: evaluated markers, region order
  std::vector<Index> region;         // size = [M]: region number of each marker
  std::vector<std::string> regions;  // region names
  std::vector<Index> frames;         // size = [N_c]: kept capture frames; frames[0] = its rest frame
  Eigen::MatrixXd rest;              // size = [M, 3], mm: positions at its rest frame
  Eigen::MatrixXd displacement;      // size = [N_c, 3M], mm: column 3j + a, from its rest frame;
                                     // with a low-rank form [N_c, r], the coefficients
  /// Empty, or the low-rank form's basis (low_rank()), size = [r, 3M]: the displacements are
  /// displacement * basis.
  Eigen::MatrixXd basis;
  /// The fraction of the displacements' sum of squares the form keeps (1 without low_rank()).
  double variance_kept = 1;
  std::string preprocessing;         // what was done to it before sampling (JSON text), or empty

  Index marker_count() const { return Index(markers.size()); }
  Index frame_count() const { return Index(frames.size()); }
  Index rank() const { return basis.size() ? basis.rows() : -1; }
  /// The displacements, [N_c, 3M] (the product of the low-rank form's factors when it has one).
  Eigen::MatrixXd full_displacement() const { return basis.size() ? Eigen::MatrixXd(displacement * basis) : displacement; }

  std::string serialize() const;
  /// Reads serialize()'s bytes. Throws parse_error "archive.parse" naming what was expected.
  static InputStatistics deserialize(const std::string& bytes);
};

/// `capture` (with `regions`) sampled as evaluate samples it: every `stride`-th frame, frames
/// with a missing evaluated marker dropped, displacements from the first kept frame. Refuses a
/// capture with fewer than 2 usable frames (select_frames' error, naming the capture).
inline InputStatistics input_statistics(const Capture& capture, const RegionMap& regions, Index stride,
                                        std::string preprocessing = {}) {
  require_stride(stride);
  validate_capture(capture);
  detail::SampledDisplacements x = detail::sampled_displacements(capture, regions, stride);
  InputStatistics s;
  s.source = capture.source;
  s.frame_rate = capture.frame_rate;
  s.frames_read = capture.frames();
  s.preprocessing = std::move(preprocessing);
  s.markers = std::move(x.markers);
  s.region = std::move(x.region);
  s.regions = std::move(x.regions);
  s.frames = x.sample.frames;
  s.sampled_frames = x.sample.sampled_frames;
  s.rest = std::move(x.rest);
  s.displacement = std::move(x.displacement);
  return s;
}

/// `s` in a low-rank form: its displacements D [N_c, 3M] replaced by their best rank-`rank`
/// approximation (in the sum of squares, Eckart-Young), stored as coefficients [N_c, r] times a
/// basis [r, 3M], with the fraction of D's sum of squares it keeps in variance_kept. For a dense
/// mesh (3M >> N_c) this is what a worker sends: (N_c + 3M) r values instead of N_c 3M. Computed
/// from the frame Gram D D^T = U L U^T (O(N_c^2 M)): coefficients U_r L_r^(1/2), basis
/// L_r^(-1/2) U_r^T D; r is `rank` capped at the number of positive eigenvalues. A rank of at
/// least N_c keeps D exactly as it is (no form). Deterministic (the same bytes every run).
inline InputStatistics low_rank(const InputStatistics& s, Index rank) {
  if (rank < 1) throw invalid_input("archive.rank", "a low-rank form needs a rank of at least 1, got " + std::to_string(rank));
  if (s.basis.size()) throw invalid_input("archive.rank", "capture '" + s.source + "' is in a low-rank form already");
  InputStatistics out = s;
  const Index n = s.displacement.rows();
  if (rank >= n) return out;
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(n, n);
  gram.selfadjointView<Eigen::Lower>().rankUpdate(s.displacement);
  gram.triangularView<Eigen::StrictlyUpper>() = gram.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);  // ascending eigenvalues
  const double total = eig.eigenvalues().cwiseMax(0.0).sum();
  Index r = 0;
  while (r < rank && eig.eigenvalues()(n - 1 - r) > 1e-12 * std::max(total, 1e-300)) ++r;
  Eigen::MatrixXd u(n, r);
  Eigen::VectorXd root(r);
  double kept = 0;
  for (Index i = 0; i < r; ++i) {
    u.col(i) = eig.eigenvectors().col(n - 1 - i);
    root(i) = std::sqrt(eig.eigenvalues()(n - 1 - i));
    kept += eig.eigenvalues()(n - 1 - i);
  }
  out.displacement = u * root.asDiagonal();                                          // [N_c, r]
  out.basis = root.cwiseInverse().asDiagonal() * (u.transpose() * s.displacement);  // [r, 3M]
  out.variance_kept = total > 0 ? kept / total : 1.0;
  return out;
}

/// The captures pooled (pool_inputs): a capture of their kept frames, in order, each frame the
/// first capture's rest pose plus that capture's displacement; its region map; where each
/// capture's rows begin.
struct PooledInputs {
  Capture capture;                   // [sum N_c frames, M markers]: the evaluated markers only
  RegionMap regions;                 // the first capture's regions, over capture.marker_names
  std::vector<std::string> sources;  // size = [C]
  std::vector<Index> input_begin;    // size = [C + 1]: capture c is rows [input_begin[c], input_begin[c + 1])
  /// size = [C]: per capture, its evaluated markers left out because some other capture lacks
  /// them (PoolOptions::common_markers), in its own order; empty lists otherwise.
  std::vector<std::vector<std::string>> dropped;
};

/// How pool_inputs matches the captures' markers.
struct PoolOptions {
  /// false (default): every capture must have every evaluated marker of every other; a marker
  /// missing anywhere is refused ("archive.markers", naming each marker and the capture it is
  /// missing from). true: pool on the markers that every capture has (their regions as in the
  /// first capture; a region left with none is dropped), and report the others (dropped).
  bool common_markers = false;
};

/// Stacks `inputs` in the order given (see the top), matching markers by name: the captures may
/// list their markers (their columns) in any order, and the pooled capture has the first
/// capture's order (the canonical one: the JSONs list the markers in it). A marker must be in
/// the region of the same name in every capture ("archive.regions"), so regions given by a file
/// or made from the names apply alike whatever the column order. With the first capture in its
/// own order, a capture's columns permuted give the same pooled capture, bit for bit (its
/// values are moved, never recomputed). Throws "archive.markers" for markers that are missing
/// from some capture (unless options.common_markers), or when no marker is common to all.
inline PooledInputs pool_inputs(const std::vector<InputStatistics>& inputs, const PoolOptions& options = {}) {
  if (inputs.empty()) throw invalid_input("archive.inputs", "pooling needs at least one capture");
  const InputStatistics& first = inputs.front();
  for (const InputStatistics& s : inputs) {
    const Index m = s.marker_count();
    const Index cols = s.basis.size() ? s.basis.cols() : s.displacement.cols();
    if (s.displacement.rows() != s.frame_count() || cols != 3 * m || s.rest.rows() != m ||
        Index(s.region.size()) != m || (s.basis.size() && s.basis.rows() != s.displacement.cols()))
      throw invalid_input("archive.inputs", "capture '" + s.source + "': its statistics have inconsistent sizes");
    for (Index r : s.region)
      if (r < 0 || r >= Index(s.regions.size()))
        throw invalid_input("archive.inputs", "capture '" + s.source + "': a marker's region is out of range");
  }
  std::vector<NameIndex> index;
  for (const InputStatistics& s : inputs) index.emplace_back(s.markers);
  // Every marker of any capture, in order of first appearance (the first capture's first), and
  // whether all captures have it (hashed: a dense mesh has 10^4-10^5 markers).
  std::vector<std::string> every;
  std::unordered_set<std::string> listed;
  for (const InputStatistics& s : inputs)
    for (const std::string& name : s.markers)
      if (listed.insert(name).second) every.push_back(name);
  std::vector<std::string> missing;    // "'NAME' is missing from 'SOURCE'"
  std::unordered_set<std::string> kept;  // the markers that every capture has
  for (const std::string& name : every) {
    bool everywhere = true;
    for (std::size_t c = 0; c < inputs.size(); ++c)
      if (index[c].find(name) < 0) {
        everywhere = false;
        missing.push_back("'" + name + "' is missing from '" + inputs[c].source + "'");
      }
    if (everywhere) kept.insert(name);
  }
  if (!missing.empty() && !options.common_markers) {
    std::string list;
    const std::size_t shown = std::min<std::size_t>(missing.size(), 12);
    for (std::size_t i = 0; i < shown; ++i) list += (i ? "; " : "") + missing[i];
    if (missing.size() > shown) list += "; and " + std::to_string(missing.size() - shown) + " more";
    throw invalid_input("archive.markers", "the captures cannot be pooled: " + list +
                                               " (every capture needs the same markers, in any column order; "
                                               "--common-markers pools on the markers they all have)");
  }
  if (kept.empty())
    throw invalid_input("archive.markers", "the captures cannot be pooled: no evaluated marker is in every one of them");
  // Kept markers in the first capture's order (its markers are grouped by region, in its
  // region order); each must be in a region of the same name everywhere.
  std::vector<Index> in_first;  // canonical marker j -> its index in the first capture
  for (Index j = 0; j < first.marker_count(); ++j)
    if (kept.count(first.markers[std::size_t(j)])) in_first.push_back(j);
  const Index m = Index(in_first.size());
  std::vector<std::vector<Index>> column(inputs.size());  // capture c: canonical j -> its marker index
  for (std::size_t c = 0; c < inputs.size(); ++c) {
    const InputStatistics& s = inputs[c];
    for (Index j = 0; j < m; ++j) {
      const std::string& name = first.markers[std::size_t(in_first[std::size_t(j)])];
      const Index at = index[c].find(name);
      const std::string& want = first.regions[std::size_t(first.region[std::size_t(in_first[std::size_t(j)])])];
      const std::string& got = s.regions[std::size_t(s.region[std::size_t(at)])];
      if (got != want)
        throw invalid_input("archive.regions", "the captures cannot be pooled: marker '" + name + "' is in region '" +
                                                   want + "' in '" + first.source + "' but in region '" + got +
                                                   "' in '" + s.source + "' (every capture needs the same regions)");
      column[c].push_back(at);
    }
  }
  PooledInputs p;
  Index rows = 0;
  for (const InputStatistics& s : inputs) rows += s.frame_count();
  for (Index j = 0; j < m; ++j) p.capture.marker_names.push_back(first.markers[std::size_t(in_first[std::size_t(j)])]);
  p.capture.frame_rate = first.frame_rate;
  p.capture.positions.resize(rows, 3 * m);
  std::string joined;
  Index row = 0;
  for (std::size_t c = 0; c < inputs.size(); ++c) {
    const InputStatistics& s = inputs[c];
    p.sources.push_back(s.source);
    p.input_begin.push_back(row);
    joined += (joined.empty() ? "" : ",") + s.source;
    std::vector<std::string> left_out;
    for (const std::string& name : s.markers)
      if (!kept.count(name)) left_out.push_back(name);
    p.dropped.push_back(std::move(left_out));
    const Eigen::MatrixXd d = s.full_displacement();
    for (Index i = 0; i < s.frame_count(); ++i, ++row)
      for (Index j = 0; j < m; ++j)
        for (Index a = 0; a < 3; ++a)
          p.capture.positions(row, 3 * j + a) =
              first.rest(in_first[std::size_t(j)], a) + d(i, 3 * column[c][std::size_t(j)] + a);
  }
  p.input_begin.push_back(row);
  p.capture.source = joined;
  for (std::size_t r = 0; r < first.regions.size(); ++r) {
    Region g{first.regions[r], {}};
    for (Index j = 0; j < m; ++j)
      if (first.region[std::size_t(in_first[std::size_t(j)])] == Index(r)) g.markers.push_back(p.capture.marker_names[std::size_t(j)]);
    if (!g.markers.empty()) p.regions.regions.push_back(std::move(g));  // a region left empty is dropped
  }
  return p;
}

/// The pooled captures prepared for evaluation with one block per capture (see the top):
/// prepare_evaluation at stride 1 (the captures are already sampled), then the blocks set to
/// the captures' rows and d.inputs / d.input_begin filled. `protocol.stride` is kept as given
/// (the captures' sampling, for the report); `protocol.folds` becomes the number of captures.
/// With 2 captures each is held out once and the layout chosen on the other alone: a nested
/// fold's training data (training_data, nested.hpp) is then one capture, cut into
/// single_capture_inner_folds contiguous blocks for the methods that cross-validate inside it.
/// Refuses fewer than 2 captures ("evaluate.by_input") and a capture of fewer than 2 kept frames.
template <typename Kernel = DefaultKernel>
EvaluationData prepare_by_input(const Capture& capture, const RegionMap& regions, const std::vector<std::string>& sources,
                                const std::vector<Index>& input_begin, EvaluationProtocol protocol = {},
                                Kernel&& kernel = Kernel()) {
  const Index c = Index(sources.size());
  if (c < 2)
    throw invalid_input("evaluate.by_input", "leave-one-capture-out needs at least 2 captures, got " + std::to_string(c));
  if (Index(input_begin.size()) != c + 1 || input_begin.front() != 0 || input_begin.back() != capture.frames())
    throw invalid_input("evaluate.by_input", "the captures' rows must span the pooled capture's " +
                                                 std::to_string(capture.frames()) + " frames");
  for (Index i = 0; i < c; ++i)
    if (input_begin[std::size_t(i + 1)] - input_begin[std::size_t(i)] < 2)
      throw invalid_input("evaluate.too_few_frames", "capture '" + sources[std::size_t(i)] +
                                                         "' keeps fewer than 2 frames; each held-out capture needs 2");
  const Index stride = protocol.stride;
  protocol.stride = 1;
  protocol.folds = 2;  // any count the frames allow: the blocks are replaced below
  EvaluationData d = prepare_evaluation(capture, regions, protocol, std::forward<Kernel>(kernel));
  d.protocol.stride = stride;
  d.protocol.folds = c;
  d.fold_begin = input_begin;
  d.input_begin = input_begin;
  d.inputs = sources;
  return d;
}

/// prepare_by_input on pool_inputs()'s result.
template <typename Kernel = DefaultKernel>
EvaluationData prepare_by_input(const PooledInputs& pooled, EvaluationProtocol protocol = {}, Kernel&& kernel = Kernel()) {
  return prepare_by_input(pooled.capture, pooled.regions, pooled.sources, pooled.input_begin, protocol,
                          std::forward<Kernel>(kernel));
}

// ---- serialisation ---------------------------------------------------------------------------

namespace detail {
struct ByteWriter {
  std::string out;
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out += char((v >> (8 * i)) & 0xff);
  }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    u64(bits);
  }
  void text(const std::string& s) {
    u64(s.size());
    out += s;
  }
};

struct ByteReader {
  const std::string& in;
  std::size_t at;
  std::uint64_t u64(const char* what) {
    if (in.size() - at < 8) fail(what);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= std::uint64_t(static_cast<unsigned char>(in[at + std::size_t(i)])) << (8 * i);
    at += 8;
    return v;
  }
  /// A count of items of `item_bytes` each that must fit in what is left.
  Index count(const char* what, std::size_t item_bytes) {
    const std::uint64_t n = u64(what);
    if (n > std::uint64_t(1) << 40 || (item_bytes > 0 && n > (in.size() - at) / item_bytes)) fail(what);
    return Index(n);
  }
  double f64(const char* what) {
    const std::uint64_t bits = u64(what);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  std::string text(const char* what) {
    const Index n = count(what, 1);
    std::string s = in.substr(at, std::size_t(n));
    at += std::size_t(n);
    return s;
  }
  [[noreturn]] void fail(const char* what) const {
    throw parse_error("archive.parse", "<input statistics>", "byte " + std::to_string(at),
                      std::string("the bytes end or are inconsistent before ") + what);
  }
};
inline const char* input_statistics_magic() { return "optimark-input-statistics 1\n"; }
}  // namespace detail

inline std::string InputStatistics::serialize() const {
  detail::ByteWriter w;
  w.out = detail::input_statistics_magic();
  w.text(source);
  w.f64(frame_rate);
  w.u64(std::uint64_t(frames_read));
  w.u64(std::uint64_t(sampled_frames));
  w.u64(markers.size());
  for (std::size_t j = 0; j < markers.size(); ++j) {
    w.text(markers[j]);
    w.u64(std::uint64_t(region[j]));
  }
  w.u64(regions.size());
  for (const auto& r : regions) w.text(r);
  w.u64(frames.size());
  for (Index f : frames) w.u64(std::uint64_t(f));
  for (Index j = 0; j < rest.rows(); ++j)
    for (Index a = 0; a < 3; ++a) w.f64(rest(j, a));
  w.u64(std::uint64_t(displacement.cols()));
  for (Index c = 0; c < displacement.cols(); ++c)
    for (Index i = 0; i < displacement.rows(); ++i) w.f64(displacement(i, c));
  w.u64(std::uint64_t(basis.rows()));
  for (Index c = 0; c < basis.cols(); ++c)
    for (Index i = 0; i < basis.rows(); ++i) w.f64(basis(i, c));
  w.f64(variance_kept);
  w.text(preprocessing);
  return std::move(w.out);
}

inline InputStatistics InputStatistics::deserialize(const std::string& bytes) {
  const std::string magic = detail::input_statistics_magic();
  if (bytes.compare(0, magic.size(), magic) != 0)
    throw parse_error("archive.parse", "<input statistics>", "byte 0", "expected 'optimark-input-statistics 1'");
  detail::ByteReader r{bytes, magic.size()};
  InputStatistics s;
  s.source = r.text("the source");
  s.frame_rate = r.f64("the frame rate");
  s.frames_read = Index(r.u64("the frame count"));
  s.sampled_frames = Index(r.u64("the sampled frame count"));
  const Index m = r.count("the markers", 16);
  for (Index j = 0; j < m; ++j) {
    s.markers.push_back(r.text("a marker name"));
    s.region.push_back(Index(r.u64("a marker's region")));
  }
  const Index g = r.count("the regions", 8);
  for (Index i = 0; i < g; ++i) s.regions.push_back(r.text("a region name"));
  for (Index reg : s.region)
    if (reg < 0 || reg >= g) r.fail("a marker's region (out of range)");
  const Index n = r.count("the frames", 8);
  for (Index i = 0; i < n; ++i) s.frames.push_back(Index(r.u64("a frame index")));
  if (double(m) * 3.0 * 8.0 > double(bytes.size() - r.at)) r.fail("the rest pose");
  s.rest.resize(m, 3);
  for (Index j = 0; j < m; ++j)
    for (Index a = 0; a < 3; ++a) s.rest(j, a) = r.f64("the rest pose");
  const Index cols = r.count("the displacements' columns", 0);
  // 3 per marker, or a low-rank form's rank, which is at most the frames: bounded either way.
  if (cols != 3 * m && cols > n) r.fail("the displacements' columns (neither 3 per marker nor a rank)");
  if (double(cols) * double(n) * 8.0 > double(bytes.size() - r.at)) r.fail("the displacements");
  s.displacement.resize(n, cols);
  for (Index c = 0; c < cols; ++c)
    for (Index i = 0; i < n; ++i) s.displacement(i, c) = r.f64("the displacements");
  const Index rank = r.count("the basis' rows", 0);
  if (double(rank) * 3.0 * double(m) * 8.0 > double(bytes.size() - r.at)) r.fail("the basis");
  if (rank > 0 ? rank != cols : cols != 3 * m) r.fail("the displacements' columns (inconsistent with the markers)");
  s.basis.resize(rank, rank > 0 ? 3 * m : 0);
  for (Index c = 0; c < s.basis.cols(); ++c)
    for (Index i = 0; i < rank; ++i) s.basis(i, c) = r.f64("the basis");
  s.variance_kept = r.f64("the variance kept");
  s.preprocessing = r.text("the preprocessing report");
  if (r.at != bytes.size()) r.fail("the end (trailing bytes)");
  return s;
}

}  // namespace optimark
