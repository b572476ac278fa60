# The optimark tool: one file per command (cmd_*.cpp) plus shared helpers (cli.cpp).
file(GLOB _commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(optimark_cli optimark.cpp cli.cpp ${_commands})
set_target_properties(optimark_cli PROPERTIES OUTPUT_NAME optimark)
target_link_libraries(optimark_cli PRIVATE optimark::optimark optimark_dev_flags
                      nlohmann_json::nlohmann_json CLI11::CLI11)
