# The optimark tool: one file per command (cmd_*.cpp) plus shared helpers (cli.cpp).
file(GLOB _commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(optimark_cli optimark.cpp cli.cpp ${_commands})
set_target_properties(optimark_cli PROPERTIES OUTPUT_NAME optimark)
target_link_libraries(optimark_cli PRIVATE optimark::optimark optimark_dev_flags
                      nlohmann_json::nlohmann_json CLI11::CLI11)
# Every command parses Eigen, CLI11 and nlohmann/json: parse them once for the tool.
target_precompile_headers(optimark_cli PRIVATE <Eigen/Core> <CLI/CLI.hpp> <nlohmann/json.hpp>
                          <string> <vector> <functional>)
