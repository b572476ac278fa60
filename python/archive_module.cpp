// The archive's tasks (python/optimark/archive.py runs them on Dask): each is one library call
// on bytes, so a task's result is the same wherever it runs.
//   _input_statistics(path, source, stride, options)  one capture read and prepared, as bytes
//                                                      (io::read_input_statistics, serialize();
//                                                      options["rank"]: its low-rank form)
//   _ByInput(stats, request)                           the pooled captures prepared for the
//                                                      leave-one-capture-out evaluation
//     .choose(method, draw, choice)                    one choice (MethodComparison::choose_on)
//     .document(chosen)                                rows from every choice, the evaluate JSON
//   _pooled_layout(stats, method, k, ...)              one layout on the pooled captures
// The composition is the CLI's (apps/cmd_evaluate.cpp: the same library calls in the same
// order), so the document is `optimark evaluate --inputs ... --folds by-input --json`'s text.
#include <optimark/support/svd_instance.hpp>  // first: the SVD is compiled in instances/
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optimark/support/allocator.hpp>
#include <optimark/compare/evaluation.hpp>
#include <optimark/eval/by_input.hpp>
#include <optimark/fast/simd_covariance.hpp>
#include <optimark/io/evaluation_json.hpp>
#include <optimark/io/json.hpp>
#include <optimark/io/preprocess.hpp>
#include <optimark/select/method_layout.hpp>
#include <optimark/select/registry.hpp>

#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace py = pybind11;
using optimark::Index;
using json = nlohmann::ordered_json;

namespace {

std::vector<optimark::InputStatistics> statistics_of(const std::vector<py::bytes>& stats) {
  std::vector<std::string> raw;
  for (const auto& b : stats) raw.push_back(std::string(b));
  py::gil_scoped_release release;
  std::vector<optimark::InputStatistics> out;
  for (const auto& r : raw) out.push_back(optimark::InputStatistics::deserialize(r));
  return out;
}

template <typename T>
T get(const py::dict& d, const char* key, T fallback) {
  return d.contains(key) ? d[key].cast<T>() : fallback;
}

py::bytes input_statistics(const std::string& path, const std::string& source, Index stride, const py::dict& o) {
  optimark::io::PreprocessOptions p;
  p.fill_gaps = get<Index>(o, "fill_gaps", 0);
  p.fill_method = get<std::string>(o, "fill_method", "linear");
  p.stabilize = get<std::string>(o, "stabilize", "none");
  p.regions_file = get<std::string>(o, "regions", "");
  p.regions_by_prefix = get<bool>(o, "regions_by_prefix", false);
  const Index rank = get<Index>(o, "rank", 0);
  if (rank < 0) throw optimark::invalid_input("cli.input_rank", "the input rank must be at least 0 (0 = exact)");
  std::string bytes;
  {
    py::gil_scoped_release release;
    optimark::InputStatistics s = optimark::io::read_input_statistics(path, p, stride);
    if (rank > 0) s = optimark::low_rank(s, rank);
    s.source = source;  // as the user named it (the CLI's JSON shows the path as given)
    bytes = s.serialize();
  }
  return py::bytes(bytes);
}

/// The request of `optimark evaluate` from the archive's options (the CLI's option names).
optimark::EvaluationRequest request_of(const py::dict& r) {
  optimark::EvaluationRequest q;
  q.methods = get<std::vector<std::string>>(r, "methods", q.methods);
  q.counts = get<std::vector<Index>>(r, "counts", q.counts);
  q.nested = true;  // by-input: the layout is chosen again without each capture
  q.draws = get<Index>(r, "draws", 20);
  q.seed = get<std::uint64_t>(r, "seed", 1);
  q.greedy_symmetric = !get<bool>(r, "no_symmetry", false);
  q.greedy_region_minimum = !get<bool>(r, "no_region_minimum", false);
  q.constraints.fixed_names = get<std::vector<std::string>>(r, "fixed", {});
  q.constraints.forbidden_names = get<std::vector<std::string>>(r, "forbidden", {});
  q.constraints.min_spacing_mm = get<double>(r, "min_spacing", 0.0);
  q.constraints.symmetric = get<bool>(r, "symmetric_pairs", false);
  q.constraints.one_per_region = get<bool>(r, "region_minimum", false);
  q.threads = get<int>(r, "threads", 1);
  return q;
}

struct PyByInput {
  std::vector<optimark::InputStatistics> stats;
  optimark::PooledInputs pooled;  // outlives run.settings (the seed method's capture)
  optimark::EvaluationData d;
  optimark::EvaluationRequest q;
  optimark::EvaluationRun run;
  std::unique_ptr<optimark::MethodComparison> cmp;
  std::string credit;

  PyByInput(const std::vector<py::bytes>& bytes, const py::dict& r) : stats(statistics_of(bytes)), q(request_of(r)) {
    const std::string extra = get<std::string>(r, "credit", "");
    const Index stride = get<Index>(r, "stride", 5);
    const double ridge = get<double>(r, "ridge", 1e-6);
    const bool common_markers = get<bool>(r, "common_markers", false);
    py::gil_scoped_release release;
    optimark::PoolOptions pool;
    pool.common_markers = common_markers;
    pooled = optimark::pool_inputs(stats, pool);
    optimark::EvaluationProtocol protocol;
    protocol.stride = stride;
    protocol.ridge = ridge;
    d = optimark::prepare_by_input(pooled, protocol, optimark::SimdCovariance(q.threads));
    for (Index k : q.counts)
      if (k > d.marker_count())
        throw optimark::invalid_input("cli.counts", "count " + std::to_string(k) + " exceeds the " +
                                                        std::to_string(d.marker_count()) + " evaluated markers");
    run = optimark::evaluation_setup(pooled.capture, pooled.regions, d, q);
    optimark::check_request(d, q, run);
    cmp = std::make_unique<optimark::MethodComparison>(d, true);
    cmp->threads = q.threads;
    credit = optimark::io::inputs_credit(pooled.sources, extra);
  }

  Index choices() const { return cmp->choices(); }
  Index draws(const std::string& method) const { return method == "random" ? q.draws : 1; }

  std::string choose(const std::string& method, Index draw, Index t) const {
    py::gil_scoped_release release;
    const auto methods = optimark::request_methods(method, run, q);
    if (draw < 0 || draw >= Index(methods.size()))
      throw optimark::invalid_input("archive.draw", "draw " + std::to_string(draw) + " of method '" + method +
                                                        "' is outside 0.." + std::to_string(methods.size() - 1));
    const optimark::LayoutMethod& m = *methods[std::size_t(draw)];
    const optimark::SelectionConstraints c = optimark::method_constraints(m, run);
    optimark::check_constraints(m, c);
    json out = json::array();
    for (const auto& l : cmp->choose_on(m, t, q.counts, c)) out.push_back(optimark::io::clustered_layout_to_json(l));
    return out.dump();
  }

  /// chosen[method][draw][choice]: choose()'s text.
  std::string document(const std::map<std::string, std::vector<std::vector<std::string>>>& chosen) {
    py::gil_scoped_release release;
    run.rows.clear();
    for (const auto& name : q.methods) {
      const auto it = chosen.find(name);
      if (it == chosen.end()) throw optimark::invalid_input("archive.choices", "no choices for method '" + name + "'");
      const auto methods = optimark::request_methods(name, run, q);
      if (it->second.size() != methods.size())
        throw optimark::invalid_input("archive.choices", "method '" + name + "' needs " +
                                                             std::to_string(methods.size()) + " draws of choices");
      std::vector<std::vector<optimark::MethodRow>> per_draw;
      for (std::size_t i = 0; i < methods.size(); ++i) {
        std::vector<std::vector<optimark::ClusteredLayout>> layouts;
        for (const auto& text : it->second[i]) {
          std::vector<optimark::ClusteredLayout> at;
          for (const auto& l : json::parse(text)) at.push_back(optimark::io::clustered_layout_from_json(l));
          layouts.push_back(std::move(at));
        }
        per_draw.push_back(cmp->rows(*methods[i], q.counts, layouts));
      }
      const std::vector<optimark::MethodRow> got =
          name == "random" ? optimark::MethodComparison::mean_rows(per_draw) : per_draw.front();
      run.rows.insert(run.rows.end(), got.begin(), got.end());
    }
    optimark::finish_evaluation(run, q);
    return optimark::io::by_input_evaluation_json(stats, d, run, q, credit).dump(2) + "\n";
  }
};

/// One layout of `method` with `k` markers on the pooled captures (layout --inputs --method):
/// (names, indices into the evaluated markers, note, the layout JSON).
py::tuple pooled_layout(const std::vector<py::bytes>& bytes, const std::string& method, Index k,
                        const std::vector<std::string>& fixed, const std::vector<std::string>& forbidden,
                        double min_spacing, Index stride, int threads, bool common_markers) {
  const std::vector<optimark::InputStatistics> stats = statistics_of(bytes);
  std::vector<std::string> names;
  std::vector<Index> indices;
  std::string note, text;
  {
    py::gil_scoped_release release;
    optimark::PoolOptions pool;
    pool.common_markers = common_markers;
    const optimark::PooledInputs pooled = optimark::pool_inputs(stats, pool);
    optimark::EvaluationProtocol protocol;
    protocol.stride = 1;
    const optimark::EvaluationData d =
        stats.size() >= 3 ? optimark::prepare_by_input(pooled, protocol, optimark::SimdCovariance(threads))
                          : optimark::prepare_evaluation(pooled.capture, pooled.regions, protocol,
                                                         optimark::SimdCovariance(threads));
    if (k < 1 || k > d.marker_count())
      throw optimark::invalid_input("cli.target_count", "n_markers " + std::to_string(k) + " is outside 1.." +
                                                            std::to_string(d.marker_count()));
    optimark::MethodSettings settings;
    settings.capture = &pooled.capture;
    settings.regions = pooled.regions;
    settings.threads = threads;
    const optimark::MethodChoice choice = optimark::method_with_constraints(method, settings, fixed, forbidden, min_spacing);
    const auto& m = choice.method;
    const optimark::SelectionConstraints& constraints = choice.constraints;
    const optimark::ClusteredLayout chosen = m->choose(d, k, constraints);
    optimark::check_layout(*m, d, k, chosen);
    for (Index j : chosen.selected) {
      names.push_back(d.markers[std::size_t(j)]);
      indices.push_back(j);
    }
    note = chosen.note;
    const optimark::LayoutResult result = optimark::method_layout(pooled.capture, pooled.regions, d, chosen, k);
    optimark::io::LayoutReport full = optimark::io::layout_report(result, pooled.capture);
    full.extra_parameters["method"] = method;
    if (min_spacing > 0) full.extra_parameters["min_spacing_mm"] = min_spacing;
    if (!note.empty()) full.extra_parameters["method_note"] = note;
    json inputs = json::array();
    for (const auto& s : stats) inputs.push_back(optimark::io::input_to_json(s));
    full.extra_parameters["input_stride"] = stride;
    full.extra_parameters["inputs"] = inputs;
    text = optimark::io::format_layout_json(full);
  }
  return py::make_tuple(names, indices, note, text);
}

/// Dask's nanny starts each worker with MALLOC_TRIM_THRESHOLD_=65536, so that freed memory goes
/// back to the OS. With it glibc also stops adapting its mmap threshold, and every temporary
/// of more than 128 KiB (the evaluation's [N, 3M] matrices) is mapped and page-faulted anew:
/// the document task of the four AnimFace takes took 6.6 s on a worker against 0.68 s with
/// the thresholds below. Where that variable is set, the archive's tasks raise both thresholds
/// (64 MiB mmap, 128 MiB trim) for their process; elsewhere nothing is changed. Returns whether
/// it did.
bool tune_worker_malloc() {
  if (std::getenv("MALLOC_TRIM_THRESHOLD_") == nullptr) return false;
  optimark::AllocatorSettings s;
  s.mmap_threshold = std::size_t(64) << 20;
  s.trim_threshold = std::size_t(128) << 20;
  s.arenas = 0;  // a worker's threads keep glibc's arenas
  return optimark::apply_allocator_settings(s);
}

}  // namespace

void bind_archive(py::module_& m) {
  m.def("_tune_worker_malloc", &tune_worker_malloc);
  m.def("_input_statistics", &input_statistics, py::arg("path"), py::arg("source"), py::arg("stride"),
        py::arg("options"), "One capture read, preprocessed and sampled: InputStatistics::serialize()'s bytes");
  m.def("_input_statistics_summary", [](const py::bytes& b) {
    const optimark::InputStatistics s = optimark::InputStatistics::deserialize(std::string(b));
    return py::make_tuple(s.source, s.frame_count(), s.marker_count());
  });
  py::class_<PyByInput>(m, "_ByInput")
      .def(py::init<const std::vector<py::bytes>&, const py::dict&>(), py::arg("stats"), py::arg("request"))
      .def("choices", &PyByInput::choices)
      .def("draws", &PyByInput::draws)
      .def("choose", &PyByInput::choose)
      .def("document", &PyByInput::document);
  m.def("_pooled_layout", &pooled_layout, py::arg("stats"), py::arg("method"), py::arg("k"), py::arg("fixed"),
        py::arg("forbidden"), py::arg("min_spacing"), py::arg("stride"), py::arg("threads"),
        py::arg("common_markers") = false);
}
