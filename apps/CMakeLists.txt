# The optimark tool: one file per command (cmd_*.cpp) plus shared helpers (cli.cpp) and the
# seed method's layout at each precision and metric (seed_layout.cpp).
file(GLOB _commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
# seed_layout.cpp first: its unity file ("methods", below) is the longest compile, and Ninja
# starts a target's objects in the order they are listed.
add_executable(optimark_cli seed_layout.cpp optimark.cpp cli.cpp ${_commands})
set_target_properties(optimark_cli PROPERTIES OUTPUT_NAME optimark)
target_link_libraries(optimark_cli PRIVATE optimark::optimark optimark_dev_flags optimark_viewer_assets
                      optimark_svd_instance nlohmann_json::nlohmann_json CLI11::CLI11)
# Every command parses Eigen, CLI11 and nlohmann/json: parse them once for the tool. The SVD's
# extern declaration comes first in every file: it is compiled once, in instances/.
target_precompile_headers(optimark_cli PRIVATE <optimark/support/svd_instance.hpp> <Eigen/Core> <CLI/CLI.hpp>
                          <nlohmann/json.hpp> <string> <vector> <functional>)

# The library is header-only, so every file of the tool compiles the library code it calls
# (and CLI11's), and two files that call the same code compile it twice. By default the tool
# is built as two unity files, one per core of a 2-core machine:
# - "methods": `layout` and `evaluate`, the two commands that build layout methods (the
#   optimiser, the comparison, the nested evaluation), which then compile that code once, and
#   the seed method's six instantiations (seed_layout.cpp);
# - "commands": every other command and the shared helpers, among them the file readers
#   (cli.cpp's read_mesh and read_takes, which layout and evaluate call instead of the
#   library's: called there directly, the six readers were compiled in both files, and
#   "methods" took 9 % more CPU, 143.9 against 132.3 s compiled side by side).
# The QR method's SVD, the largest piece of template code "methods" compiled, is compiled
# apart (instances/, shared with the tests and the Python module), a third file beside them.
# On the 2-core workplace machine with clang 14 the two unity files took the tool's build
# from 150 s (one object per file) to 79 s. A developer editing one command may prefer
# -DOPTIMARK_UNITY_CLI=OFF (one object per file, each rebuilt alone).
option(OPTIMARK_UNITY_CLI "Build the optimark tool as two unity files" ON)
if(OPTIMARK_UNITY_CLI)
  set_target_properties(optimark_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(cmd_layout.cpp cmd_evaluate.cpp seed_layout.cpp PROPERTIES UNITY_GROUP methods)
  set(_others optimark.cpp cli.cpp ${_commands})
  list(FILTER _others EXCLUDE REGEX "cmd_(layout|evaluate)[.]cpp$")
  set_source_files_properties(${_others} PROPERTIES UNITY_GROUP commands)
endif()
