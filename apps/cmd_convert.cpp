// optimark convert: read a capture in one format, optionally clean it (gap filling, head
// stabilisation), write it in another. Formats by extension.
#include <optimark/io/capture_file.hpp>

#include "cli.hpp"

namespace optimark_cli {
namespace {

struct ConvertArgs {
  Preprocess pre;
  std::string out;
  bool quiet = false;
};

int run(const ConvertArgs& a) {
  const Log log{a.quiet};
  if (a.pre.input.empty()) throw optimark::invalid_input("cli.convert_input", "convert needs --input FILE");
  refuse_overwrite(a.out, {a.pre.input});
  Preprocess pre = a.pre;
  const Input in = pre.load(log);
  optimark::io::write_capture(a.out, in.capture);
  log("wrote %s: %lld frames, %lld markers", a.out.c_str(), static_cast<long long>(in.capture.frames()),
      static_cast<long long>(in.capture.markers()));
  return 0;
}

}  // namespace

Command add_convert_command(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand("convert", "convert a capture between formats (.c3d .trc .csv .ma in; .c3d .trc .csv out)");
  args->pre.add_options(cmd);
  // --out as every other command; --output, its former name, kept as an alias.
  cmd->add_option("--out,--output", args->out, "output capture (.c3d, .trc, .csv)")->required();
  cmd->add_flag("--quiet,-q", args->quiet, "no progress messages on stderr");
  return {cmd, [args] { return run(*args); }};
}

}  // namespace optimark_cli
