// optimark from Python (the extension module optimark._optimark; python/optimark/__init__.py
// is the package users import). Every call goes to the library: this file converts arrays and
// errors, releases the GIL around the work, and composes nothing the CLI composes differently
// (layout reports through io::layout_report, evaluation rows through io/evaluation_json.hpp).
//
// Arrays. Positions are (T, M, 3) float64 or float32, mm, NaN = missing. The library's capture
// stores them as a column-major [T, 3M] matrix (types.hpp): marker m's axis a is column 3m + a.
// A numpy view of that memory has strides (s, 3 T s, T s) for item size s; read_capture,
// builtin_capture, synthesize_dense and Capture(frames, markers) hand out such views, whose
// base is the Capture that owns the memory, and every call given one uses the capture in place:
// no copy. Any other array is copied once into a capture (a transpose the kernels need).
// correlation() reads F-order, C-order and the library's own arrays in place (any positive strides).
#include <optimark/support/svd_instance.hpp>  // first: the SVD is compiled in instances/
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optimark/support/allocator.hpp>
#include <optimark/clean/stabilize.hpp>
#include <optimark/correlation.hpp>
#include <optimark/covariance.hpp>
#include <optimark/compare/evaluation.hpp>
#include <optimark/eval/linear_map.hpp>
#include <optimark/select/method.hpp>
#include <optimark/select/registry.hpp>
#include <optimark/fast/default_kernel.hpp>
#include <optimark/fast/simd_covariance.hpp>
#include <optimark/html/layout_page.hpp>
#include <optimark/io/capture_file.hpp>
#include <optimark/io/evaluation_json.hpp>
#include <optimark/io/json.hpp>
#include <optimark/layout.hpp>
#include <optimark/rig/fit_rig.hpp>
#include <optimark/io/rig_gltf.hpp>
#include <optimark/sample.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face.hpp>
#include <optimark/version.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "viewer_assets.hpp"

namespace py = pybind11;
using optimark::Index;

void bind_archive(py::module_& m);  // python/archive_module.cpp: the archive's tasks

namespace {

/// A capture owned by C++ and shared with Python (positions views keep it alive).
struct PyCapture {
  optimark::Capture capture;
  optimark::RegionMap regions;  // the built-in capture's regions; else empty
};

int all_cores() { return int(std::max(1u, std::thread::hardware_concurrency())); }

int checked_threads(const std::optional<int>& threads) {
  const int t = threads ? *threads : all_cores();
  if (t < 1) throw optimark::invalid_input("python.threads", "threads must be at least 1, got " + std::to_string(t));
  return t;
}

/// The (T, M, 3) float64 view of `owner`'s positions (no copy; the view keeps `owner` alive).
py::array positions_view(const std::shared_ptr<PyCapture>& owner) {
  const optimark::Capture& c = owner->capture;
  const auto t = py::ssize_t(c.frames()), m = py::ssize_t(c.markers());
  const auto s = py::ssize_t(sizeof(double));
  py::object base = py::cast(owner);
  return py::array(py::dtype::of<double>(), {t, m, py::ssize_t(3)}, {s, 3 * t * s, t * s},
                   const_cast<double*>(c.positions.data()), base);
}

/// The capture behind `positions` when it is a view of a PyCapture's whole positions, else null.
std::shared_ptr<PyCapture> backing_capture(const py::array& positions) {
  py::handle base = positions.base();
  if (!base || !py::isinstance<PyCapture>(base)) return nullptr;
  auto owner = py::cast<std::shared_ptr<PyCapture>>(base);
  const optimark::Capture& c = owner->capture;
  const auto s = py::ssize_t(sizeof(double));
  if (positions.dtype().is(py::dtype::of<double>()) && positions.ndim() == 3 && positions.shape(0) == c.frames() &&
      positions.shape(1) == c.markers() && positions.shape(2) == 3 && positions.data() == c.positions.data() &&
      positions.strides(0) == s && positions.strides(1) == 3 * c.frames() * s && positions.strides(2) == c.frames() * s)
    return owner;
  return nullptr;
}

/// True when `a`'s elements fill one block of memory without gaps, in some axis order.
bool dense(const py::array& a) {
  std::vector<std::pair<py::ssize_t, py::ssize_t>> dims;  // (stride, extent) of the axes longer than 1
  for (py::ssize_t d = 0; d < a.ndim(); ++d)
    if (a.shape(d) > 1) dims.emplace_back(a.strides(d), a.shape(d));
  std::sort(dims.begin(), dims.end());
  py::ssize_t expected = a.itemsize();
  for (const auto& [stride, extent] : dims) {
    if (stride != expected) return false;
    expected *= extent;
  }
  return true;
}

/// Refuses what is not (T, M, 3) float64 / float32: ValueError naming the problem.
void check_positions(const py::array& a) {
  if (a.ndim() != 3 || a.shape(2) != 3)
    throw optimark::invalid_input("python.shape", "positions must have shape (frames, markers, 3), got " +
                                                      std::string(py::str(py::tuple(py::cast(std::vector<py::ssize_t>(
                                                          a.shape(), a.shape() + a.ndim()))))));
  if (!a.dtype().is(py::dtype::of<double>()) && !a.dtype().is(py::dtype::of<float>()))
    throw optimark::invalid_input("python.dtype", "positions must be float64 or float32 (mm, NaN = missing), got " +
                                                      std::string(py::str(a.dtype())));
  // A view with gaps between its elements (positions[::2], a slice of markers) would be
  // copied behind the caller's back; we ask for the copy to be explicit instead. Dense memory
  // in any axis order (C, F, the library's own (s, 3Ts, Ts)) is accepted.
  if (!dense(a))
    throw optimark::invalid_input("python.layout",
                                  "positions is a non-contiguous view; pass np.ascontiguousarray(positions) (a copy)");
}

/// Copies (T, M, 3) `a` (elements of type Src, any strides) into `out`, the library's
/// column-major [T, 3M] layout (column 3m + a). In blocks of frames, so that the rows a block
/// reads stay in cache while every column of it is written (a C-ordered array read column by
/// column would miss the cache on every element: 140 ms instead of ~15 ms at 141 x 6000).
template <typename Src, typename Dst>
void transpose_into(const py::array& a, Dst* out) {
  const py::ssize_t t = a.shape(0), m = a.shape(1), s0 = a.strides(0), s1 = a.strides(1), s2 = a.strides(2);
  const char* base = static_cast<const char*>(a.data());
  constexpr py::ssize_t block = 64;
  for (py::ssize_t f0 = 0; f0 < t; f0 += block) {
    const py::ssize_t f1 = std::min(t, f0 + block);
    for (py::ssize_t j = 0; j < m; ++j)
      for (py::ssize_t ax = 0; ax < 3; ++ax) {
        Dst* column = out + (3 * j + ax) * t;
        const char* src = base + j * s1 + ax * s2;
        for (py::ssize_t f = f0; f < f1; ++f) column[f] = Dst(*reinterpret_cast<const Src*>(src + f * s0));
      }
  }
}

void copy_into(const py::array& a, optimark::Capture& c) {
  c.positions.resize(Index(a.shape(0)), 3 * Index(a.shape(1)));
  if (a.dtype().is(py::dtype::of<double>())) transpose_into<double>(a, c.positions.data());
  else transpose_into<float>(a, c.positions.data());
}

std::vector<std::string> default_names(Index m) {
  std::vector<std::string> n;
  for (Index j = 0; j < m; ++j) n.push_back("M" + std::to_string(j));
  return n;
}

/// The capture `positions` and `names` describe: the backing one in place, else a copy.
std::shared_ptr<PyCapture> to_capture(const py::array& positions, const std::optional<std::vector<std::string>>& names,
                                      double rate, const std::string& source) {
  if (auto owner = backing_capture(positions)) {
    if (names && *names != owner->capture.marker_names) {
      if (Index(names->size()) != owner->capture.markers())
        throw optimark::invalid_input("python.names", std::to_string(names->size()) + " names for " +
                                                          std::to_string(owner->capture.markers()) + " markers");
      auto copy = std::make_shared<PyCapture>(*owner);  // renamed: a capture of its own
      copy->capture.marker_names = *names;
      return copy;
    }
    return owner;
  }
  check_positions(positions);
  auto owner = std::make_shared<PyCapture>();
  optimark::Capture& c = owner->capture;
  const Index m = Index(positions.shape(1));
  if (names && Index(names->size()) != m)
    throw optimark::invalid_input("python.names", std::to_string(names->size()) + " names for " + std::to_string(m) +
                                                      " markers (positions.shape[1])");
  c.marker_names = names ? *names : default_names(m);
  c.frame_rate = rate;
  c.source = source;
  {
    py::gil_scoped_release release;  // the copy of a large capture takes a while
    copy_into(positions, c);
    optimark::validate_capture(c);
  }
  return owner;
}

optimark::RegionMap regions_from(const py::object& regions, const PyCapture& owner) {
  if (regions.is_none()) {
    if (!owner.regions.regions.empty()) return owner.regions;
    return optimark::RegionMap::single(owner.capture);
  }
  if (py::isinstance<py::str>(regions)) return optimark::io::read_regions_json(regions.cast<std::string>());
  optimark::RegionMap map;
  for (auto item : regions.cast<py::dict>())
    map.regions.push_back({item.first.cast<std::string>(), item.second.cast<std::vector<std::string>>()});
  return map;
}

py::object json_to_python(const nlohmann::ordered_json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

// ---- capture files ------------------------------------------------------------------------

py::tuple capture_tuple(const std::shared_ptr<PyCapture>& owner) {
  return py::make_tuple(positions_view(owner), owner->capture.marker_names, owner->capture.frame_rate);
}

py::tuple read_capture(const std::string& path) {
  auto owner = std::make_shared<PyCapture>();
  optimark::io::CaptureReadResult r;
  {
    py::gil_scoped_release release;
    r = optimark::io::read_capture(path);
  }
  if (!r.warnings.empty()) {
    auto warn = py::module_::import("warnings").attr("warn");
    for (const auto& w : r.warnings) warn(w);
  }
  owner->capture = std::move(r.capture);
  return capture_tuple(owner);
}

void write_capture(const std::string& path, const py::array& positions, const std::optional<std::vector<std::string>>& names,
                   double rate) {
  auto owner = to_capture(positions, names, rate, path);
  py::gil_scoped_release release;
  optimark::io::write_capture(path, owner->capture);
}

py::tuple builtin_capture() {
  auto owner = std::make_shared<PyCapture>();
  optimark::SynthCapture s = optimark::synthesize_face();
  owner->capture = std::move(s.capture);
  owner->regions = std::move(s.regions);
  return capture_tuple(owner);
}

py::tuple synthesize_dense(Index markers, Index frames, std::uint64_t seed, bool head_motion) {
  auto owner = std::make_shared<PyCapture>();
  {
    py::gil_scoped_release release;
    owner->capture = optimark::synthesize_dense(markers, frames, seed);
    if (head_motion) optimark::add_rigid_head_motion(owner->capture);
  }
  return capture_tuple(owner);
}

// ---- layout -------------------------------------------------------------------------------

/// A layout and the report `optimark layout --json` writes for it.
struct PyLayout {
  optimark::LayoutResult result;
  optimark::io::LayoutReport report;
  // The capture laid out (after stabilisation), which to_html() draws: shared with the
  // capture's owner, not copied (a copy would double the memory of a dense capture;
  // python/tests/test_matrix_free.py).
  std::shared_ptr<const optimark::Capture> capture;
};

template <typename Metric>
optimark::LayoutResult run_layout(const optimark::Capture& c, const optimark::RegionMap& map,
                                  const optimark::LayoutParameters& p, int threads) {
  return optimark::LayoutOptimizer<double, Metric>(p, {}, {}, optimark::SimdCovariance(threads)).run(c, map);
}

PyLayout layout(const py::array& positions, const std::optional<std::vector<std::string>>& names,
                const py::object& regions, Index stride, double refinement, std::optional<Index> target_count,
                const std::string& metric, const py::object& stabilize, std::optional<int> threads, double rate,
                const std::string& source, Index matrix_free_threshold) {
  if (metric != "pearson-sum" && metric != "pearson-mean" && metric != "rv")
    throw optimark::invalid_input("python.metric", "metric must be pearson-sum, pearson-mean or rv, got '" + metric + "'");
  auto owner = to_capture(positions, names, rate, source);
  const optimark::RegionMap map = regions_from(regions, *owner);
  const int team = checked_threads(threads);
  optimark::LayoutParameters p;
  p.stride = stride;
  p.refinement = refinement;
  p.target_count = target_count ? *target_count : 0;
  p.matrix_free_threshold = matrix_free_threshold;
  std::optional<optimark::StabilizeOptions> stab;
  if (!stabilize.is_none()) {
    stab.emplace();
    if (py::isinstance<py::str>(stabilize)) {
      if (stabilize.cast<std::string>() != "auto")
        throw optimark::invalid_input("python.stabilize", "stabilize must be None, 'auto' or a list of marker names");
    } else {
      stab->markers = stabilize.cast<std::vector<std::string>>();
    }
  }
  PyLayout out;
  py::gil_scoped_release release;
  const optimark::Capture* c = &owner->capture;
  optimark::io::LayoutReportOptions report;
  optimark::StabilizeResult st;
  if (stab) {
    st = optimark::stabilize(*c, *stab);
    report.sections["stabilization"] = optimark::io::stabilization_to_json(st.report);
    c = &st.capture;
  }
  out.result = metric == "pearson-mean" ? run_layout<optimark::PearsonMean>(*c, map, p, team)
               : metric == "rv"         ? run_layout<optimark::RvCoefficient>(*c, map, p, team)
                                        : run_layout<optimark::PearsonSum>(*c, map, p, team);
  out.report = optimark::io::layout_report(out.result, *c, report);
  if (stab) out.capture = std::make_shared<const optimark::Capture>(std::move(st.capture));
  else out.capture = std::shared_ptr<const optimark::Capture>(owner, &owner->capture);  // aliasing: keeps owner alive
  // As the CLI's report: the kernel's team (the output is the same for any) and the method.
  out.report.extra_parameters["threads"] = team;
  out.report.extra_parameters["method"] = "seed";
  return out;
}

py::dict layout_clusters(const PyLayout& l) {
  py::dict d;
  for (const auto& g : l.result.regions) {
    py::list clusters;
    for (const auto& c : g.clustering.clusters) {
      py::list members;
      for (Index m : c.members) members.append(g.markers[std::size_t(m)]);
      clusters.append(py::make_tuple(g.markers[std::size_t(c.representative)], members));
    }
    d[py::str(g.name)] = clusters;
  }
  return d;
}

// ---- correlation --------------------------------------------------------------------------

template <typename Scalar>
py::array to_numpy(const optimark::Matrix<Scalar>& m) {
  py::array_t<Scalar> out({py::ssize_t(m.rows()), py::ssize_t(m.cols())});
  auto v = out.template mutable_unchecked<2>();
  for (Index i = 0; i < m.rows(); ++i)
    for (Index j = 0; j < m.cols(); ++j) v(i, j) = m(i, j);
  return out;
}

template <typename Scalar>
py::object consolidated(optimark::AxisCorrelations<Scalar>&& r, const std::string& metric) {
  if (metric == "per-axis") return py::make_tuple(to_numpy(r[0]), to_numpy(r[1]), to_numpy(r[2]));
  optimark::Matrix<Scalar> s = metric == "pearson-mean" ? optimark::PearsonMean{}.consolidate(std::move(r))
                                                        : optimark::PearsonSum{}.consolidate(std::move(r));
  return to_numpy(s);
}

template <typename Scalar, typename Kernel>
optimark::AxisCorrelations<Scalar> listwise(const optimark::Capture& c, Index stride, Kernel&& kernel) {
  optimark::ResolvedRegion all{"all", {}};
  for (Index j = 0; j < c.markers(); ++j) all.markers.push_back(j);
  const optimark::RegionSample<Scalar> s = optimark::sample_region<Scalar>(c, all, stride);
  return optimark::pearson_per_axis(s, kernel);
}

template <typename Scalar>
py::object correlation_of(const py::array& positions, const std::string& metric, const std::string& kernel,
                          int threads, Index stride) {
  // The SIMD kernel reads the three axes in place, whatever the array's (positive) strides:
  // frame t of marker j on axis a at base + t * frame_step + j * ld + a * axis_step. Frames
  // contiguous (the library's views, F order: frame_step 1) are packed directly; a frame-major
  // array (C order, numpy's default: frame_step 3M) is packed from each frame's row (AVX-512) or
  // gathered panel by panel as it is packed (fast/detail/simd_engine.hpp), the same results bit
  // for bit. Other strides take one
  // blocked copy into the library's layout. A NaN (a gap) shows in the result; the call then
  // goes the listwise way (frames with a gap dropped), as the library's layout does.
  const py::ssize_t sz = py::ssize_t(sizeof(Scalar));
  if (kernel == "simd" && stride == 1 && positions.shape(0) >= 2) {
    const Index n = Index(positions.shape(0)), m = Index(positions.shape(1));
    optimark::Matrix<Scalar> copy;
    const Scalar* base = nullptr;
    Index ld = 0, axis_step = 0, frame_step = 1;
    bool in_place = true;
    for (int d = 0; d < 3; ++d) in_place = in_place && positions.strides(d) > 0 && positions.strides(d) % sz == 0;
    // Frames contiguous need columns at least n apart (the kernel's leading dimension).
    if (in_place && positions.strides(0) == sz) in_place = positions.strides(1) / sz >= n;
    if (in_place) {
      base = static_cast<const Scalar*>(positions.data());
      frame_step = Index(positions.strides(0) / sz);
      ld = Index(positions.strides(1) / sz);
      axis_step = Index(positions.strides(2) / sz);
    }
    optimark::AxisCorrelations<Scalar> r;
    {
      py::gil_scoped_release release;
      if (!base) {
        copy.resize(n, 3 * m);
        transpose_into<Scalar>(positions, copy.data());
        base = copy.data();
        ld = 3 * n;
        axis_step = n;
      }
      const Scalar* data[3] = {base, base + axis_step, base + 2 * axis_step};
      const Index lds[3] = {ld, ld, ld};
      r = optimark::SimdCovariance(threads).fused_correlation(data, lds, n, m, frame_step);
    }
    bool finite = true;
    for (const auto& a : r) finite = finite && a.allFinite();
    if (finite) return consolidated<Scalar>(std::move(r), metric);
  }
  auto owner = to_capture(positions, std::nullopt, 60.0, "numpy");
  optimark::AxisCorrelations<Scalar> r;
  {
    py::gil_scoped_release release;
    if (kernel == "simd") r = listwise<Scalar>(owner->capture, stride, optimark::SimdCovariance(threads));
    else if (kernel == "rank-update") r = listwise<Scalar>(owner->capture, stride, optimark::RankUpdateCovariance());
    else r = listwise<Scalar>(owner->capture, stride, optimark::NaiveCovariance());
  }
  return consolidated<Scalar>(std::move(r), metric);
}

py::object correlation(const py::array& positions, const std::string& metric, const std::string& kernel,
                       std::optional<int> threads, Index stride) {
  check_positions(positions);
  if (metric != "pearson-sum" && metric != "pearson-mean" && metric != "per-axis")
    throw optimark::invalid_input("python.metric", "metric must be pearson-sum, pearson-mean or per-axis, got '" +
                                                       metric + "'");
  if (kernel != "simd" && kernel != "rank-update" && kernel != "naive")
    throw optimark::invalid_input("python.kernel", "kernel must be simd, rank-update or naive, got '" + kernel + "'");
  optimark::require_stride(stride);
  const int team = checked_threads(threads);
  if (positions.dtype().is(py::dtype::of<float>())) return correlation_of<float>(positions, metric, kernel, team, stride);
  return correlation_of<double>(positions, metric, kernel, team, stride);
}

// ---- selection and evaluation -------------------------------------------------------------

/// What MarkerSelector.fit keeps: the evaluation data of the fitted capture, the layout and
/// the reconstruction map fitted on all its kept frames.
struct PySelection {
  std::shared_ptr<PyCapture> owner;
  optimark::EvaluationData data;
  optimark::ClusteredLayout layout;
  optimark::LinearMap map;
};

optimark::EvaluationProtocol protocol_of(Index stride, Index folds, double ridge) {
  optimark::EvaluationProtocol p;
  p.stride = stride;
  p.folds = folds;
  p.ridge = ridge;
  return p;
}

std::shared_ptr<PySelection> select_markers(const py::array& positions, const std::optional<std::vector<std::string>>& names,
                                            const py::object& regions, Index k, const std::string& method,
                                            const std::vector<std::string>& fixed, const std::vector<std::string>& forbidden,
                                            double min_spacing, Index stride, Index folds, double ridge,
                                            std::optional<int> threads) {
  auto sel = std::make_shared<PySelection>();
  sel->owner = to_capture(positions, names, 60.0, "numpy");
  const optimark::RegionMap map = regions_from(regions, *sel->owner);
  const int team = checked_threads(threads);
  optimark::MethodSettings settings;
  settings.capture = &sel->owner->capture;
  settings.regions = map;
  settings.threads = team;
  // As `optimark evaluate`: regions are not a rule unless asked.
  const optimark::MethodChoice choice =
      optimark::method_with_constraints(method, settings, fixed, forbidden, min_spacing, /*one_per_region=*/false);
  const auto& m = choice.method;
  const optimark::SelectionConstraints& constraints = choice.constraints;
  py::gil_scoped_release release;
  sel->data = optimark::prepare_evaluation(sel->owner->capture, map, protocol_of(stride, folds, ridge),
                                           optimark::SimdCovariance(team));
  if (k < 1 || k > sel->data.marker_count())
    throw optimark::invalid_input("python.n_markers", "n_markers " + std::to_string(k) + " is outside 1.." +
                                                          std::to_string(sel->data.marker_count()));
  sel->layout = m->choose(sel->data, k, constraints);
  optimark::check_layout(*m, sel->data, k, sel->layout);
  const Eigen::MatrixXd x = optimark::detail::selected_columns(sel->data.displacement, sel->layout.selected);
  sel->map = optimark::fit_linear_map(x, sel->data.displacement, ridge);
  return sel;
}

std::vector<std::string> selected_names(const PySelection& s) {
  std::vector<std::string> n;
  for (Index j : s.layout.selected) n.push_back(s.data.markers[std::size_t(j)]);
  return n;
}

/// Every evaluated marker's positions (T, M, 3) from the selected markers' (T, K, 3).
py::array predict(const PySelection& s, const py::array& partial) {
  check_positions(partial);
  const Index k = Index(s.layout.selected.size()), m = s.data.marker_count();
  if (partial.shape(1) != k)
    throw optimark::invalid_input("python.shape", "predict needs the " + std::to_string(k) +
                                                      " selected markers' positions, shape (frames, " + std::to_string(k) +
                                                      ", 3), got " + std::to_string(partial.shape(1)) + " markers");
  auto in = to_capture(partial, std::nullopt, 60.0, "numpy");
  const Index t = in->capture.frames();
  Eigen::MatrixXd x(t, 3 * k);
  for (Index i = 0; i < k; ++i)
    for (Index a = 0; a < 3; ++a)
      x.col(3 * i + a) = in->capture.positions.col(3 * i + a).array() - s.data.rest(s.layout.selected[std::size_t(i)], a);
  Eigen::MatrixXd est;
  {
    py::gil_scoped_release release;
    est = (x * s.map.coefficients).rowwise() + s.map.intercept;
  }
  py::array_t<double> out({py::ssize_t(t), py::ssize_t(m), py::ssize_t(3)});
  auto v = out.mutable_unchecked<3>();
  for (Index f = 0; f < t; ++f)
    for (Index j = 0; j < m; ++j)
      for (Index a = 0; a < 3; ++a) v(f, j, a) = s.data.rest(j, a) + est(f, 3 * j + a);
  return out;
}

/// The protocol's cross-validated linear RMSE (mm) of the selected markers on `positions`:
/// each block reconstructed by a map fitted on the others (eval/linear_map.hpp). On the fitted
/// data it is `optimark evaluate`'s rmse_mm for the method and K.
double score(const PySelection& s, const py::array& positions, const std::optional<std::vector<std::string>>& names,
             const py::object& regions, std::optional<int> threads) {
  auto owner = to_capture(positions, names ? names : std::optional<std::vector<std::string>>(s.owner->capture.marker_names),
                          60.0, "numpy");
  const optimark::RegionMap map = regions_from(regions, *owner);
  const int team = checked_threads(threads);
  py::gil_scoped_release release;
  const optimark::EvaluationData d =
      optimark::prepare_evaluation(owner->capture, map, s.data.protocol, optimark::SimdCovariance(team));
  std::vector<Index> selected;
  for (Index j : s.layout.selected) {
    const Index i = d.find(s.data.markers[std::size_t(j)]);
    if (i < 0)
      throw optimark::invalid_input("python.unknown_marker", "selected marker '" + s.data.markers[std::size_t(j)] +
                                                                 "' is not among the scored capture's evaluated markers");
    selected.push_back(i);
  }
  return optimark::evaluate_linear(d, selected).overall.rmse_mm;
}

py::object evaluate(const py::array& positions, const std::optional<std::vector<std::string>>& names,
                    const py::object& regions, const std::vector<std::string>& methods, const std::vector<Index>& counts,
                    bool nested, Index stride, Index folds, double ridge, Index draws, std::uint64_t seed,
                    const std::vector<std::string>& fixed, const std::vector<std::string>& forbidden,
                    double min_spacing, std::optional<int> threads) {
  auto owner = to_capture(positions, names, 60.0, "numpy");
  const optimark::RegionMap map = regions_from(regions, *owner);
  optimark::EvaluationRequest q;
  q.methods = methods;
  q.counts = counts;
  q.nested = nested;
  q.draws = draws;
  q.seed = seed;
  q.constraints.fixed_names = fixed;
  q.constraints.forbidden_names = forbidden;
  q.constraints.min_spacing_mm = min_spacing;
  q.threads = checked_threads(threads);
  nlohmann::ordered_json out;
  {
    py::gil_scoped_release release;
    const optimark::EvaluationData d = optimark::prepare_evaluation(owner->capture, map, protocol_of(stride, folds, ridge),
                                                                    optimark::SimdCovariance(q.threads));
    const optimark::EvaluationRun run = optimark::evaluate_methods(owner->capture, map, d, q);
    out["results"] = optimark::io::evaluation_rows_to_json(run, d, seed);
    out["recommended"] = optimark::io::recommendations_to_json(run.recommended);
  }
  return json_to_python(out);
}


// ---- driving rigs (rig/fit_rig.hpp) ---------------------------------------------------------

/// A fitted driving model, u(t) = c + d(t) W (rig/driving_model.hpp).
struct PyRig {
  optimark::DrivingModel model;
};

/// A C-order copy of `m` as a 2-D numpy array (a row vector: 1-D).
py::array rig_numpy(const Eigen::MatrixXd& m, bool vector = false) {
  py::array_t<double> out = vector ? py::array_t<double>(py::ssize_t(m.size()))
                                   : py::array_t<double>({py::ssize_t(m.rows()), py::ssize_t(m.cols())});
  double* o = out.mutable_data();
  for (Index i = 0; i < m.rows(); ++i)
    for (Index j = 0; j < m.cols(); ++j) o[i * m.cols() + j] = m(i, j);
  return out;
}

/// fit_rig: `layout` is an optimark.Layout (its clusters: any model) or a list of marker names
/// (linear and sparse: the vertices are then every marker of the capture).
PyRig fit_rig(const py::array& positions, const std::optional<std::vector<std::string>>& names, const py::object& layout,
              const std::string& model, Index max_markers, Index stride, Index folds,
              const std::optional<std::vector<double>>& ridges, const std::optional<py::array>& mesh_vertices,
              const std::optional<std::vector<std::vector<Index>>>& mesh_faces, std::optional<int> threads, double rate) {
  auto owner = to_capture(positions, names, rate, "numpy");
  const optimark::Capture& c = owner->capture;
  std::vector<optimark::LayoutCluster> clusters;
  if (py::isinstance<PyLayout>(layout)) {
    clusters = optimark::layout_clusters(layout.cast<const PyLayout&>().result);
  } else {
    const auto chosen = layout.cast<std::vector<std::string>>();
    if (chosen.empty()) throw optimark::invalid_input("python.layout", "layout names no marker");
    if (model == "influence")
      throw optimark::invalid_input("python.layout", "the influence model needs a layout's clusters: pass the "
                                                     "optimark.Layout that optimark.layout returned");
    for (const std::string& n : chosen) clusters.push_back({n, "", {n}, 0, ""});
    // Every marker of the capture a vertex: members of the first cluster (no model here reads
    // the clusters but influence).
    for (const std::string& n : c.marker_names)
      if (std::find(chosen.begin(), chosen.end(), n) == chosen.end()) clusters.front().members.push_back(n);
  }
  optimark::RigFitParameters p;
  p.model = model;
  p.max_markers = max_markers;
  p.stride = stride;
  p.folds = folds;
  if (ridges) p.ridges = *ridges;
  p.threads = checked_threads(threads);
  optimark::Mesh mesh;
  if (mesh_vertices) {
    const auto v = mesh_vertices->cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
    if (v.ndim() != 2 || v.shape(1) != 3)
      throw optimark::invalid_input("python.shape", "mesh_vertices must have shape (V, 3)");
    mesh.vertices.resize(Index(v.shape(0)), 3);
    for (Index i = 0; i < mesh.vertices.rows(); ++i)
      for (Index a = 0; a < 3; ++a) mesh.vertices(i, a) = v.at(i, a);
    if (mesh_faces)
      for (const auto& f : *mesh_faces) mesh.faces.push_back({f, {}, {}});
  } else if (mesh_faces) {
    throw optimark::invalid_input("python.mesh", "mesh_faces without mesh_vertices");
  }
  PyRig out;
  py::gil_scoped_release release;
  out.model = optimark::fit_driving_model(c, clusters, nullptr, mesh_vertices ? &mesh : nullptr, p);
  return out;
}

/// Rig.drive: the vertices' positions (T, V, 3) mm driven by a capture of the rig's markers.
py::array rig_drive(const PyRig& rig, const py::array& positions, const std::optional<std::vector<std::string>>& names,
                    Index rest_frame, std::optional<int> threads) {
  const Index k = rig.model.marker_count();
  if (!names && (positions.ndim() != 3 || Index(positions.shape(1)) != k))
    throw optimark::invalid_input("python.names", "without names, positions must hold the rig's " + std::to_string(k) +
                                                      " markers in its order (Rig.markers)");
  auto owner = to_capture(positions, names ? names : std::optional<std::vector<std::string>>(rig.model.markers), 60.0,
                          "numpy");
  const Index t = owner->capture.frames(), v = rig.model.vertices();
  py::array_t<double> out({py::ssize_t(t), py::ssize_t(v), py::ssize_t(3)});
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    const optimark::LayoutTracks tracks = optimark::performance_tracks(owner->capture, rig.model.markers, rest_frame);
    rig.model.check();
    // (T, V, 3) C-order is [T, 3V] row-major: the product d W written in place, in blocks of
    // frames on the threads (each element is the same sum whatever the blocks).
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    Eigen::RowVectorXd base = rig.model.offset;
    for (Index i = 0; i < v; ++i)
      for (Index a = 0; a < 3; ++a) base(3 * i + a) += rig.model.rest(i, a);
    const Index block = 64, blocks = (t + block - 1) / block;
    optimark::parallel_for(blocks, checked_threads(threads), [&](Index b) {
      const Index f0 = b * block, n = std::min(block, t - f0);
      Eigen::Map<RowMajor> u(o + f0 * 3 * v, n, 3 * v);
      u.noalias() = tracks.displacement.middleRows(f0, n) * rig.model.weights;
      u.rowwise() += base;
    });
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_optimark, m) {
  bind_archive(m);
  m.doc() = "optimark: optimized facial motion-capture marker layouts (the C++ library, from Python)";
  m.attr("__version__") = optimark::version_string;

  // Library errors carry their stable id: "[optimark.region.too_few_frames] ...".
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const optimark::io_error& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const optimark::invalid_input& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<PyCapture, std::shared_ptr<PyCapture>>(m, "Capture",
                                                    "Marker trajectories owned by the library; .positions is a "
                                                    "(T, M, 3) view of them that every call uses in place")
      .def(py::init([](Index frames, Index markers, std::optional<std::vector<std::string>> names, double rate) {
             if (frames < 1 || markers < 1)
               throw optimark::invalid_input("python.shape", "a capture needs at least 1 frame and 1 marker");
             auto owner = std::make_shared<PyCapture>();
             owner->capture.positions = Eigen::MatrixXd::Constant(frames, 3 * markers, std::nan(""));
             owner->capture.marker_names = names ? *names : default_names(markers);
             if (Index(owner->capture.marker_names.size()) != markers)
               throw optimark::invalid_input("python.names", "names and markers differ in count");
             owner->capture.frame_rate = rate;
             owner->capture.source = "python";
             return owner;
           }),
           py::arg("frames"), py::arg("markers"), py::arg("names") = py::none(), py::arg("rate") = 60.0)
      .def_property_readonly("positions", [](const std::shared_ptr<PyCapture>& self) { return positions_view(self); })
      .def_property_readonly("names", [](const PyCapture& self) { return self.capture.marker_names; })
      .def_property_readonly("rate", [](const PyCapture& self) { return self.capture.frame_rate; })
      .def_property_readonly("source", [](const PyCapture& self) { return self.capture.source; });

  m.def("read_capture", &read_capture, py::arg("path"),
        "Reads C3D, TRC, CSV or Maya ASCII (by extension): (positions (T, M, 3) float64 mm, names, rate)");
  m.def("write_capture", &write_capture, py::arg("path"), py::arg("positions"), py::arg("names") = py::none(),
        py::arg("rate") = 60.0, "Writes C3D, TRC or CSV (by extension), atomically");
  m.def("builtin_capture", &builtin_capture, "The CLI's built-in synthetic capture: (positions, names, rate)");
  m.def("builtin_regions", [] {
    const optimark::SynthCapture s = optimark::synthesize_face();
    py::dict d;
    for (const auto& r : s.regions.regions) d[py::str(r.name)] = r.markers;
    return d;
  });
  m.def("synthesize_dense", &synthesize_dense, py::arg("markers"), py::arg("frames"), py::arg("seed") = 1,
        py::arg("head_motion") = false, "A dense synthetic capture (synth/dense.hpp): (positions, names, rate)");

  py::class_<PyLayout>(m, "Layout", "A layout and its report (the CLI's layout JSON)")
      .def_property_readonly("markers",
                             [](const PyLayout& l) {
                               std::vector<std::string> n;
                               for (const auto& k : l.result.layout) n.push_back(k.name);
                               return n;
                             })
      .def_property_readonly("clusters", &layout_clusters,
                             "per region: [(representative, [members])], in creation order")
      .def_property_readonly("refinement", [](const PyLayout& l) { return l.result.refinement; })
      .def_property_readonly("kernel", [](const PyLayout& l) { return l.result.kernel; })
      .def("to_json", [](const PyLayout& l) { return optimark::io::format_layout_json(l.report); },
           "The report, byte for byte what `optimark layout --json` writes")
      .def(
          "to_html",
          [](const PyLayout& l, const std::string& credit, const std::string& title) {
            optimark::html::LayoutPageOptions o;
            o.credit = credit;
            o.title = title;
            return optimark::html::layout_page(*l.capture, l.result, o).text(optimark::html::embedded_viewer_assets());
          },
          py::arg("credit") = "", py::arg("title") = "",
          "The 3D viewer page (one self-contained HTML file, three.js inlined): what `optimark layout --html` "
          "writes for the same layout");
  m.def("layout", &layout, py::arg("positions"), py::arg("names") = py::none(), py::arg("regions") = py::none(),
        py::arg("stride") = 5, py::arg("refinement") = 1.0, py::arg("target_count") = py::none(),
        py::arg("metric") = "pearson-sum", py::arg("stabilize") = py::none(), py::arg("threads") = py::none(),
        py::arg("rate") = 60.0, py::arg("source") = "numpy", py::arg("matrix_free_threshold") = 4096);
  m.def("correlation", &correlation, py::arg("positions"), py::arg("metric") = "pearson-sum",
        py::arg("kernel") = "simd", py::arg("threads") = py::none(), py::arg("stride") = 1);
  m.def("kernel_description", [] { return optimark::kernel_description(optimark::SimdCovariance()); });

  py::class_<PySelection, std::shared_ptr<PySelection>>(m, "_Selection")
      .def_property_readonly("selected", &selected_names)
      .def_property_readonly("indices",
                             [](const PySelection& s) {
                               std::vector<Index> i;
                               for (Index j : s.layout.selected) i.push_back(s.data.capture_index[std::size_t(j)]);
                               return i;
                             })
      .def_property_readonly("evaluated", [](const PySelection& s) { return s.data.markers; })
      .def_property_readonly("note", [](const PySelection& s) { return s.layout.note; })
      .def("predict", &predict)
      .def("score", &score, py::arg("positions"), py::arg("names") = py::none(), py::arg("regions") = py::none(),
           py::arg("threads") = py::none());
  m.def("_select", &select_markers, py::arg("positions"), py::arg("names"), py::arg("regions"), py::arg("k"),
        py::arg("method"), py::arg("fixed"), py::arg("forbidden"), py::arg("min_spacing"), py::arg("stride"), py::arg("folds"),
        py::arg("ridge"), py::arg("threads"));
  m.def("method_names", [] { return optimark::method_names(); });
  m.def("tune_allocator", [] { return optimark::tune_allocator(); },
        "Raise glibc's mmap and trim thresholds and keep one arena for this process, as the CLI does "
        "(optimark/allocator.hpp): dense captures' large temporaries are reused instead of mapped and "
        "page-faulted anew, the results are the same. Call it first, before other threads start; it leaves "
        "an allocator set through MALLOC_*_ variables alone. Returns whether it changed anything.");
  m.def("evaluate", &evaluate, py::arg("positions"), py::arg("names") = py::none(), py::arg("regions") = py::none(),
        py::arg("methods") = optimark::method_names(), py::arg("counts") = std::vector<Index>{6, 10, 15, 20},
        py::arg("nested") = false, py::arg("stride") = 5, py::arg("folds") = 5, py::arg("ridge") = 1e-6,
        py::arg("draws") = 20, py::arg("seed") = 1, py::arg("fixed") = std::vector<std::string>{},
        py::arg("forbidden") = std::vector<std::string>{}, py::arg("min_spacing") = 0.0, py::arg("threads") = py::none(),
        "The rows of `optimark evaluate --json`: {'results': [...], 'recommended': [...]}");
  py::class_<PyRig>(m, "Rig", "A driving rig: every vertex's displacement u(t) = c + d(t) W from the layout markers' "
                              "displacements d(t) (rig/driving_model.hpp)")
      .def_property_readonly("markers", [](const PyRig& r) { return r.model.markers; })
      .def_property_readonly("model", [](const PyRig& r) { return r.model.model; })
      .def_property_readonly("ridge", [](const PyRig& r) { return r.model.ridge; })
      .def_property_readonly("rmse_mm", [](const PyRig& r) { return r.model.fit.rmse_mm; },
                             "held-out vertex RMSE (mm): the block cross-validation at the chosen ridge")
      .def_property_readonly("edge_rmse_mm", [](const PyRig& r) { return r.model.fit.edge_rmse_mm; })
      .def_property_readonly("rest", [](const PyRig& r) { return rig_numpy(r.model.rest); }, "(V, 3) mm")
      .def_property_readonly("offset", [](const PyRig& r) { return rig_numpy(r.model.offset, true); }, "c, (3V,) mm")
      .def_property_readonly("weights", [](const PyRig& r) { return rig_numpy(Eigen::MatrixXd(r.model.weights)); },
                             "W as a dense (3K, 3V) array (the rig stores it sparse)")
      .def("info", [](const PyRig& r) { return json_to_python(optimark::io::rig_info(r.model)); },
           "what `optimark rig --json` writes: the model, markers, ridge, what it was fitted on, its held-out error")
      .def("drive", &rig_drive, py::arg("positions"), py::arg("names") = py::none(), py::arg("rest_frame") = 0,
           py::arg("threads") = py::none(),
           "Positions (T, V, 3) mm of the vertices driven by `positions` (T, M, 3) of the rig's markers (matched "
           "by `names`, extra markers ignored; without names, the rig's markers in order), displacements from "
           "`rest_frame`, a missing sample holding the last one; on `threads` (default all cores), the same numbers");
  m.def("fit_rig", &fit_rig, py::arg("positions"), py::arg("names") = py::none(), py::arg("layout") = py::none(),
        py::arg("model") = "sparse", py::arg("max_markers") = 8, py::arg("stride") = 1, py::arg("folds") = 5,
        py::arg("ridges") = py::none(), py::arg("mesh_vertices") = py::none(), py::arg("mesh_faces") = py::none(),
        py::arg("threads") = py::none(), py::arg("rate") = 60.0,
        "Fits a driving rig on a dense capture, as `optimark rig` (rig/fit_rig.hpp): `layout` an optimark.Layout "
        "or a list of marker names (linear and sparse), model influence | linear | sparse");
}
