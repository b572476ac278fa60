// The steps every command runs on a capture before it is laid out or evaluated, as one call:
// gap filling (clean/gap_fill.hpp, --fill-gaps / --fill-method), stabilisation
// (clean/stabilize.hpp, --stabilize none | auto | NAME,...) and the region map (--regions FILE,
// --regions-by-prefix, else one region of every marker), with the report the JSON outputs
// carry. The CLI and the archive's workers (python/optimark/archive.py) both call it, so a
// capture read on a worker is prepared exactly as `optimark evaluate` prepares it.
// Needs nlohmann/json (Debian: nlohmann-json3-dev); not included by optimark.hpp.
#pragma once

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "../clean/gap_fill.hpp"
#include "../clean/stabilize.hpp"
#include "../errors.hpp"
#include "../eval/by_input.hpp"
#include "../regions.hpp"
#include "../types.hpp"
#include "c3d.hpp"
#include "capture_file.hpp"
#include "detail/text.hpp"
#include "json.hpp"

namespace optimark {
namespace io {

/// What to do to a capture (the CLI's options of the same names).
struct PreprocessOptions {
  /// Fill gaps of at most this many frames (0 = none). default = 0.
  Index fill_gaps = 0;
  /// "linear" or "cubic". default = linear.
  std::string fill_method = "linear";
  /// "none", "auto" or marker names NAME,NAME,... default = none.
  std::string stabilize = "none";
  /// A regions JSON file (io/json.hpp), or empty. default = none.
  std::string regions_file;
  /// Regions by name prefix (regions_by_prefix). default = false.
  bool regions_by_prefix = false;
};

/// A capture after preprocess(): the capture, its regions, the report (the JSON outputs'
/// "gap_filling" and "stabilization" objects, in that order, when done), what was done in
/// words (one line each, for a progress log) and, with gap filling, the samples filled per
/// capture marker.
struct Preprocessed {
  Capture capture;
  RegionMap regions;
  nlohmann::ordered_json report = nlohmann::ordered_json::object();
  std::vector<std::string> log;
  std::vector<Index> samples_filled_per_marker;  // empty without gap filling
};

namespace detail {
inline std::string printed(const char* format, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}
}  // namespace detail

/// The steps of PreprocessOptions on `capture` (see the top). `regions` is the map used when
/// no regions option is given (default: one region of every marker). Refuses --regions with
/// --regions-by-prefix ("cli.regions") and an unknown fill method ("cli.fill_method").
inline Preprocessed preprocess(Capture capture, const PreprocessOptions& o, RegionMap regions = {}) {
  if (!o.regions_file.empty() && o.regions_by_prefix)
    throw invalid_input("cli.regions", "--regions and --regions-by-prefix exclude each other");
  if (o.fill_method != "linear" && o.fill_method != "cubic")
    throw invalid_input("cli.fill_method", "--fill-method must be linear or cubic, got '" + o.fill_method + "'");
  Preprocessed p;
  if (regions.regions.empty()) regions = RegionMap::single(capture);
  if (o.fill_gaps > 0) {
    const auto method = o.fill_method == "cubic" ? GapFill::cubic : GapFill::linear;
    GapFillResult filled = fill_gaps(capture, o.fill_gaps, method);
    p.log.push_back("filled " + std::to_string(filled.report.gaps_filled) + " gap(s) (" +
                    std::to_string(filled.report.samples_filled) + " samples) of at most " +
                    std::to_string(o.fill_gaps) + " frames; " + std::to_string(filled.report.gaps_left) +
                    " gap(s) left");
    p.report["gap_filling"] = {{"max_frames", o.fill_gaps},
                               {"method", o.fill_method},
                               {"gaps_filled", filled.report.gaps_filled},
                               {"samples_filled", filled.report.samples_filled},
                               {"gaps_left", filled.report.gaps_left}};
    nlohmann::ordered_json per_marker = nlohmann::ordered_json::object();
    for (std::size_t m = 0; m < filled.report.filled_per_marker.size(); ++m)
      if (filled.report.filled_per_marker[m] > 0) per_marker[capture.marker_names[m]] = filled.report.filled_per_marker[m];
    p.report["gap_filling"]["samples_filled_per_marker"] = per_marker;
    p.samples_filled_per_marker = filled.report.filled_per_marker;
    capture = std::move(filled.capture);
  }
  if (o.stabilize != "none") {
    StabilizeOptions so;
    if (o.stabilize != "auto") so.markers = detail::split_words(o.stabilize, ",");
    StabilizeResult st = stabilize(capture, so);
    std::string names;
    for (const auto& n : st.report.markers) names += (names.empty() ? "" : ",") + n;
    p.log.push_back("stabilised on " + names + " (" + (st.report.automatic ? "automatic" : "given") + "): " +
                    detail::printed("RMS residual %.3f mm, max %.3f mm", st.report.rms_residual_mm,
                                    st.report.max_residual_mm));
    p.report["stabilization"] = stabilization_to_json(st.report);
    capture = std::move(st.capture);
  }
  if (!o.regions_file.empty()) regions = read_regions_json(o.regions_file);
  if (o.regions_by_prefix) regions = regions_by_prefix(capture);
  p.capture = std::move(capture);
  p.regions = std::move(regions);
  return p;
}

/// One capture of a leave-one-capture-out evaluation, read from `path` and prepared: read
/// (io/capture_file.hpp; a truncated C3D data section refused, "c3d.truncated_data"), preprocess(), input_statistics() at `stride`, the report kept as its
/// preprocessing. Every refusal names the file: the reader's parse errors do, and any other
/// invalid_input of the steps is re-thrown with "PATH: " before its message.
inline InputStatistics read_input_statistics(const std::string& path, const PreprocessOptions& o, Index stride) {
  try {
    // A C3D cut short is refused, not read to its last complete frame as `optimark layout` reads
    // it: in an archive, a take judged on part of its frames would pass unnoticed.
    const std::string ext = std::filesystem::path(path).extension().string();
    CaptureReadResult r = ext == ".c3d" || ext == ".C3D"
                              ? read_c3d(path, C3DReadOptions{C3DTruncatedData::refuse})
                              : read_capture(path);
    Preprocessed p = preprocess(std::move(r.capture), o);
    p.capture.source = path;
    return input_statistics(p.capture, p.regions, stride, p.report.dump());
  } catch (const parse_error&) {
    throw;
  } catch (const invalid_input& e) {
    const std::string what = e.what();
    if (what.find(path) != std::string::npos) throw;
    throw invalid_input(e.id(), path + ": " + what.substr(what.find(']') == std::string::npos ? 0 : what.find(']') + 2));
  }
}

}  // namespace io
}  // namespace optimark
