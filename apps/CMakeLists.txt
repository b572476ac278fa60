add_executable(optimark_cli optimark.cpp)
set_target_properties(optimark_cli PROPERTIES OUTPUT_NAME optimark)
target_link_libraries(optimark_cli PRIVATE optimark::optimark optimark_dev_flags
                      nlohmann_json::nlohmann_json CLI11::CLI11)
