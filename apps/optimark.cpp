// optimark: the command-line tool over the library. One file per command (cmd_*.cpp); this
// one registers them, parses, and turns errors into one line on stderr.
//
// Exit codes: 0 success, 2 bad input or usage (one line on stderr saying what is wrong; running
// out of memory is one: [optimark.memory.too_large]), 1 an unexpected internal error.
#include <cstdio>
#include <new>
#include <string>
#include <vector>

#include <optimark/support/allocator.hpp>
#include <optimark/version.hpp>

#include "cli.hpp"

int main(int argc, char** argv) {
  optimark::tune_allocator();  // before any thread: dense captures' temporaries reused (allocator.hpp)
  CLI::App app{"optimark " + std::string(optimark::version_string) +
               ": optimized facial motion-capture marker layouts from a dense capture"};
  app.set_version_flag("--version", std::string("optimark ") + optimark::version_string);
  app.require_subcommand(1);
  const std::vector<optimark_cli::Command> commands = {
      optimark_cli::add_layout_command(app),
      optimark_cli::add_synth_command(app),
      optimark_cli::add_convert_command(app),
      optimark_cli::add_influence_command(app),
      optimark_cli::add_rig_command(app),
      optimark_cli::add_drive_command(app),
      optimark_cli::add_evaluate_command(app),
  };
  std::string names;
  bool known = argc < 2 || argv[1][0] == '-';
  for (const auto& c : commands) {
    names += (names.empty() ? "" : ", ") + c.app->get_name();
    known = known || c.app->get_name() == argv[1];
  }
  if (!known) {
    std::fprintf(stderr, "optimark: error: unknown command '%s' (commands: %s; see optimark --help)\n", argv[1],
                 names.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "optimark: error: %s (see optimark --help)\n", e.what());
    return 2;
  }
  try {
    for (const auto& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const std::invalid_argument& e) {  // optimark::invalid_input, parse_error
    std::fprintf(stderr, "optimark: error: %s\n", e.what());
    return 2;
  } catch (const optimark::io_error& e) {
    std::fprintf(stderr, "optimark: error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // An allocation no estimate foresaw (optimark/memory.hpp guards the large ones first): the
    // input is too large for this machine, not a bug, so it is a usage error with the same id.
    std::fprintf(stderr,
                 "optimark: error: [optimark.memory.too_large] ran out of memory (std::bad_alloc); use a larger "
                 "--stride, fewer markers or methods, or a machine with more memory\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "optimark: internal error: %s\n", e.what());
    return 1;
  }
  return 2;
}
