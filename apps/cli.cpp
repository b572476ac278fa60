// Shared command-line helpers (see cli.hpp).
//
// This translation unit holds tinygltf's implementation for the whole tool: it reads the
// --mesh files (read_mesh), and in the "commands" unity file it comes before every other
// file that includes io/gltf.hpp.
#define OPTIMARK_TINYGLTF_IMPLEMENTATION
#include <optimark/io/gltf.hpp>

#include "cli.hpp"

#include <filesystem>
#include <sstream>
#include <thread>

#include <optimark/eval/by_input.hpp>
#include <optimark/io/evaluation_json.hpp>
#include <optimark/io/capture_file.hpp>
#include <optimark/io/files.hpp>
#include <optimark/io/json.hpp>
#include <optimark/io/mesh_file.hpp>
#include <optimark/synth/face.hpp>

namespace optimark_cli {

void refuse_overwrite(const std::string& output, const std::vector<std::string>& inputs) {
  if (output.empty()) return;
  std::error_code ec;
  const auto out = std::filesystem::weakly_canonical(output, ec);
  for (const auto& in : inputs) {
    if (in.empty()) continue;
    std::error_code ec2;
    if (!ec && std::filesystem::weakly_canonical(in, ec2) == out && !ec2)
      throw optimark::invalid_input("cli.output_is_input",
                                    "output '" + output + "' is the input file '" + in + "'; refusing to overwrite it");
  }
}

void Preprocess::add_options(CLI::App* app) {
  app->add_option("--input", input,
                  "capture file (.csv, .c3d, .trc, .ma); default: the built-in dense capture");
  app->add_option("--regions", regions,
                  "regions JSON {\"regions\": {name: [markers]}}; default: the built-in capture's regions, "
                  "or one region of all markers");
  app->add_flag("--regions-by-prefix", regions_by_prefix,
                "infer regions from marker names (the name up to the first _ . - or digit)");
  app->add_option("--stabilize", stabilize,
                  "head stabilisation: none (default), auto (the most rigid markers) or NAME,NAME,...");
  app->add_option("--fill-gaps", fill_gaps, "fill interior gaps of at most this many frames (default 0: off)");
  app->add_option("--fill-method", fill_method, "gap filling: linear (default) or cubic")
      ->check(CLI::IsMember({"linear", "cubic"}));
}

std::vector<std::string> split_names(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream s(list);
  std::string item;
  while (std::getline(s, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

void write_output(const Log& log, const std::string& path, const std::string& text) {
  optimark::io::write_file(path, text);
  log("wrote %s", path.c_str());
}

void add_mesh_units_option(CLI::App* cmd, std::string& units) {
  cmd->add_option("--mesh-units", units,
                  "unit of the --mesh file: auto (glTF: metres, its specification's unit; OBJ: mm), mm, cm "
                  "or m (default auto)")
      ->check(CLI::IsMember({"auto", "mm", "cm", "m"}));
}

double mesh_mm_per_unit(const std::string& units) {
  if (units == "mm") return 1.0;
  if (units == "cm") return 10.0;
  if (units == "m") return 1000.0;
  return 0.0;
}

optimark::Mesh read_mesh(const std::string& path, const std::string& units) {
  return optimark::io::read_mesh(path, mesh_mm_per_unit(units));
}

optimark::io::CaptureReadResult read_takes(const std::vector<std::string>& files) {
  return optimark::io::read_takes(files);
}

void add_up_option(CLI::App* cmd, std::string& up) {
  cmd->add_option("--up", up,
                  "with --html: the viewer's up axis, +x, -x, +y, -y, +z or -z (default auto: chosen from the data, "
                  "the largest extent with the most-moving end down; the page and the log say which)")
      ->check(CLI::IsMember({"auto", "+x", "-x", "+y", "-y", "+z", "-z"}));
}

void add_threads_option(CLI::App* cmd, int& threads) {
  threads = int(std::max(1u, std::thread::hardware_concurrency()));
  cmd->add_option("--threads", threads,
                  "threads of the covariance kernel (default all cores, here " + std::to_string(threads) +
                      "); the output is identical for any count");
}

int checked_threads(int threads) {
  if (threads < 1)
    throw optimark::invalid_input("cli.threads", "--threads must be at least 1, got " + std::to_string(threads));
  return threads;
}

Input Preprocess::load(const Log& log) {
  if (!regions.empty() && regions_by_prefix)
    throw optimark::invalid_input("cli.regions", "--regions and --regions-by-prefix exclude each other");
  Input in;
  if (input.empty()) {
    log("no --input: using the built-in dense capture (synthetic, 141 markers)");
    optimark::SynthCapture synth = optimark::synthesize_face();
    in.capture = std::move(synth.capture);
    in.regions = std::move(synth.regions);
    in.midline = std::move(synth.midline);
    in.credit = "built-in synthetic dense capture (optimark synth, seed 1)";
    in.builtin = true;
  } else {
    log("reading %s", input.c_str());
    optimark::io::CaptureReadResult r = optimark::io::read_capture(input);
    for (const auto& w : r.warnings) log("warning: %s", w.c_str());
    in.capture = std::move(r.capture);
    in.regions = optimark::RegionMap::single(in.capture);
    in.credit = "input: " + std::filesystem::path(input).filename().string();
  }
  log("%lld frames, %lld markers, %.6g Hz", static_cast<long long>(in.capture.frames()),
      static_cast<long long>(in.capture.markers()), in.capture.frame_rate);
  apply(in, log);
  return in;
}

void Preprocess::apply(Input& in, const Log& log) {
  optimark::io::Preprocessed p = optimark::io::preprocess(std::move(in.capture), options(), std::move(in.regions));
  for (const auto& line : p.log) log("%s", line.c_str());
  for (const auto& item : p.report.items()) report[item.key()] = item.value();
  if (fill_gaps > 0) samples_filled_per_marker = p.samples_filled_per_marker;
  in.capture = std::move(p.capture);
  in.regions = std::move(p.regions);
}

optimark::io::PreprocessOptions Preprocess::options() const {
  optimark::io::PreprocessOptions o;
  o.fill_gaps = fill_gaps;
  o.fill_method = fill_method;
  o.stabilize = stabilize;
  o.regions_file = regions;
  o.regions_by_prefix = regions_by_prefix;
  return o;
}

/// evaluate --folds by-input, layout --inputs (eval/by_input.hpp): each file of --inputs read and prepared on its own
/// (io::read_input_statistics: its own gap filling, stabilisation and rest frame), then pooled
/// in the order given; `in` gets the pooled capture, which the methods and pictures see.
Inputs load_inputs(const Preprocess& pre, const std::vector<std::string>& files, optimark::Index stride,
                   optimark::Index rank, bool common_markers, Input& in, const Log& log) {
  if (rank < 0) throw optimark::invalid_input("cli.input_rank", "--input-rank must be at least 0 (0 = exact)");
  Inputs out;
  std::vector<optimark::InputStatistics>& stats = out.stats;
  for (const auto& f : files) {
    log("reading %s", f.c_str());
    stats.push_back(optimark::io::read_input_statistics(f, pre.options(), stride));
    if (rank > 0) stats.back() = optimark::low_rank(stats.back(), rank);
    const optimark::InputStatistics& s = stats.back();
    if (s.rank() > 0) log("%s: rank %lld form, %.4f%% of its displacements' sum of squares kept", f.c_str(),
                          static_cast<long long>(s.rank()), 100.0 * s.variance_kept);
    log("%s: %lld of %lld frames kept (stride %lld), rest frame %lld, %lld markers", f.c_str(),
        static_cast<long long>(s.frame_count()), static_cast<long long>(s.frames_read), static_cast<long long>(stride),
        static_cast<long long>(s.frames.front()), static_cast<long long>(s.marker_count()));
  }
  optimark::PoolOptions options;
  options.common_markers = common_markers;
  optimark::PooledInputs pooled = optimark::pool_inputs(stats, options);
  for (std::size_t c = 0; c < pooled.dropped.size(); ++c)
    if (!pooled.dropped[c].empty())
      log("%s: %zu marker(s) left out, not in every capture (--common-markers)", pooled.sources[c].c_str(),
          pooled.dropped[c].size());
  in.capture = std::move(pooled.capture);
  in.regions = std::move(pooled.regions);
  in.credit = optimark::io::inputs_credit(files);
  out.sources = std::move(pooled.sources);
  out.input_begin = std::move(pooled.input_begin);
  return out;
}

}  // namespace optimark_cli
