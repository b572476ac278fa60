// Shared by the optimark tool's commands: logging, the input capture (a file or the built-in
// one), the pre-processing options every analysis command offers, and the guard that never
// lets an output overwrite an input.
//
// Each command lives in its own cmd_<name>.cpp and registers itself through an
// add_<name>_command(CLI::App&) that returns the subcommand and the function that runs it.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <optimark/errors.hpp>
#include <optimark/io/preprocess.hpp>
#include <optimark/rig/mesh.hpp>
#include <optimark/types.hpp>

namespace optimark_cli {

using json = nlohmann::ordered_json;

/// Progress on stderr, one line each, unless --quiet.
struct Log {
  bool quiet = false;
  template <typename... A>
  void operator()(const char* format, A... args) const {
    if (quiet) return;
    std::fprintf(stderr, "optimark: ");
    // A message with no arguments is text, not a format: "%" in it stays "%".
    if constexpr (sizeof...(A) == 0) std::fputs(format, stderr);
    else std::fprintf(stderr, format, args...);
    std::fprintf(stderr, "\n");
  }
};

/// Writes `text` to `path` atomically (io/detail/file_io.hpp: never a half-written file) and
/// logs "wrote PATH".
void write_output(const Log& log, const std::string& path, const std::string& text);

/// A registered command: its CLI11 subcommand and what runs it after parsing.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_layout_command(CLI::App& app);
Command add_synth_command(CLI::App& app);
Command add_convert_command(CLI::App& app);
Command add_influence_command(CLI::App& app);
Command add_drive_command(CLI::App& app);
Command add_rig_command(CLI::App& app);
Command add_evaluate_command(CLI::App& app);

/// "a,b,,c" -> {"a", "b", "c"}: the comma-separated lists of the options.
std::vector<std::string> split_names(const std::string& list);

/// Adds --mesh-units auto|mm|cm|m (the unit of the --mesh file) to `cmd`, stored in `units`.
void add_mesh_units_option(CLI::App* cmd, std::string& units);
/// Millimetres per mesh unit for a --mesh-units value: auto = 0 (the format's own: glTF
/// metres, OBJ mm), mm 1, cm 10, m 1000.
double mesh_mm_per_unit(const std::string& units);

// The file readers, compiled once, in cli.cpp (the "commands" unity file): called from
// cmd_layout.cpp and cmd_evaluate.cpp directly, the C3D, TRC, CSV, Maya, OBJ and glTF
// parsers were compiled a second time in the "methods" unity file, the tool's longest
// compile (apps/CMakeLists.txt).
/// The --mesh file (io::read_mesh) in the unit of a --mesh-units value.
optimark::Mesh read_mesh(const std::string& path, const std::string& units);
/// Several takes of the same markers back to back (io::read_takes).
optimark::io::CaptureReadResult read_takes(const std::vector<std::string>& files);

/// Adds --up auto|+x|-x|+y|-y|+z|-z (the viewer page's up axis; auto: chosen from the data,
/// html/up_axis.hpp) to `cmd`, stored in `up`.
void add_up_option(CLI::App* cmd, std::string& up);

/// Adds --threads N (the covariance kernel's team, >= 1; default = all cores, as
/// std::thread::hardware_concurrency reports, 1 when it cannot tell) to `cmd`, stored in
/// `threads`. The output does not depend on N (SimdCovariance sums in a fixed order).
void add_threads_option(CLI::App* cmd, int& threads);
/// `threads` checked: throws invalid_input "cli.threads" below 1.
int checked_threads(int threads);

/// Throws invalid_input "cli.output_is_input" when `output` names one of `inputs`.
void refuse_overwrite(const std::string& output, const std::vector<std::string>& inputs);

/// A capture with what the analysis needs around it.
struct Input {
  optimark::Capture capture;
  optimark::RegionMap regions;         // the built-in regions, a --regions file, or one region
  std::vector<std::string> midline;    // known midline markers (built-in capture), else empty
  std::string credit;                  // for pictures: where the data come from
  bool builtin = false;
};

/// The pre-processing every analysis command offers, in the order applied:
/// gap filling, head stabilisation, then the region map (file, by prefix, or one region).
struct Preprocess {
  std::string input, regions, stabilize = "none", fill_method = "linear";
  optimark::Index fill_gaps = 0;
  bool regions_by_prefix = false;
  json report = json::object();  // what was done, for the JSON outputs
  /// With --fill-gaps: samples filled, by capture marker index (the layout report's per-region sums).
  std::optional<std::vector<optimark::Index>> samples_filled_per_marker;

  /// Adds --input, --regions, --regions-by-prefix, --stabilize, --fill-gaps, --fill-method.
  void add_options(CLI::App* app);
  /// Reads the input (or builds the built-in capture) and applies the steps above.
  Input load(const Log& log);
  /// The steps above on a capture already read (e.g. several takes back to back):
  /// io::preprocess with options().
  void apply(Input& in, const Log& log);
  /// The options above as the library's (io/preprocess.hpp).
  optimark::io::PreprocessOptions options() const;
};

/// Several captures read by load_inputs: each one's statistics, and where its rows begin in the
/// pooled capture (Input::capture), which is made once (prepare_by_input reads it there).
struct Inputs {
  std::vector<optimark::InputStatistics> stats;
  std::vector<std::string> sources;
  std::vector<optimark::Index> input_begin;
  bool empty() const { return stats.empty(); }
  std::size_t size() const { return stats.size(); }
};

/// Several captures, each read and prepared on its own and sampled every `stride`-th frame
/// (io::read_input_statistics: its own gap filling, stabilisation and rest frame), pooled in
/// the order given, markers matched by name (eval/by_input.hpp pool_inputs; `common_markers`:
/// on the markers they all have); `in` gets the pooled capture and its regions. `rank` > 0:
/// each capture in its low-rank form of that rank (low_rank: the variance kept is logged).
Inputs load_inputs(const Preprocess& pre, const std::vector<std::string>& files, optimark::Index stride,
                   optimark::Index rank, bool common_markers, Input& in, const Log& log);

}  // namespace optimark_cli
