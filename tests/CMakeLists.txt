# Tests. The folders under tests/ mirror include/optimark/ (core = the top-level headers,
# fast, clean, rig, eval, select, compare, io, svg, html, synth), plus four that cut across stages: hardening
# (hostile input, numerics, regressions), cli (the built tool), packaging (consumers) and viewer
# (the HTML pages in a real browser: pytest + selenium + chromium, tests/viewer).
# Two binaries, so that the library's tests link once: optimark_tests (every folder but cli
# and packaging) and optimark_tests_cli. doctest's TEST_SUITE names become ctest labels.
find_package(doctest 2.4 REQUIRED)
include(${doctest_DIR}/doctest.cmake)

add_library(optimark_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(optimark_doctest_main PUBLIC doctest::doctest)

# Where the read-only shared data lives (../shared next to the source tree). Tests that need
# it print "SKIPPED: ..." and return when it is absent; ctest then reports them as skipped.
get_filename_component(OPTIMARK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)

# `timeout`: seconds per test case; the CLI suite runs the tool end to end, and under the
# sanitizers (scripts/test stage 2) its longest cases take several times their Release time.
function(optimark_add_test_binary target name timeout)
  add_executable(${target} ${ARGN} $<TARGET_OBJECTS:optimark_doctest_main>)
  target_link_libraries(${target} PRIVATE optimark::optimark optimark_dev_flags optimark_svd_instance
                        doctest::doctest nlohmann_json::nlohmann_json)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    OPTIMARK_SHARED_DIR="${OPTIMARK_SHARED_DIR}"
    OPTIMARK_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp_${name}"
    OPTIMARK_CLI="$<TARGET_FILE:optimark_cli>")
  # Eigen, doctest and nlohmann/json parsed once per binary, not once per file; the QR method's
  # SVD declared extern in every file (compiled once, in instances/).
  target_precompile_headers(${target} PRIVATE <optimark/support/svd_instance.hpp> <Eigen/Core>
                            <doctest/doctest.h> <nlohmann/json.hpp> <string> <vector> <filesystem>)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp_${name})
  doctest_discover_tests(${target} ADD_LABELS 1
    PROPERTIES TIMEOUT ${timeout} SKIP_REGULAR_EXPRESSION "SKIPPED: ")
endfunction()

set(_library_sources)
foreach(suite core fast clean rig eval select compare io svg html synth hardening)
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/*.cpp)
  list(APPEND _library_sources ${_sources})
endforeach()
optimark_add_test_binary(optimark_tests library 300 ${_library_sources})
# Unity files of 8 test files each: every test file compiles the library code it calls, and
# most call the same (captures, layouts, the evaluation); compiled together, that code compiles
# once per unity file. Four of them keep both cores of a 2-core machine busy. A developer
# editing one test file may prefer -DOPTIMARK_UNITY_TESTS=OFF (one object per file).
option(OPTIMARK_UNITY_TESTS "Build the library's tests as unity files of 8 test files" ON)
if(OPTIMARK_UNITY_TESTS)
  set_target_properties(optimark_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()

file(GLOB _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
optimark_add_test_binary(optimark_tests_cli cli 900 ${_cli_sources})
add_dependencies(optimark_tests_cli optimark_cli)  # the CLI suite runs the built tool

# Skipped is not passed: with the shared data made absent, a test that needs it is reported
# by ctest as skipped (SKIP_REGULAR_EXPRESSION above), never as passed.
add_test(NAME hygiene.absent_data_is_skipped
  COMMAND ${CMAKE_COMMAND} -E env OPTIMARK_SHARED_DIR=${CMAKE_CURRENT_BINARY_DIR}/no_shared_here
          ${CMAKE_CTEST_COMMAND} --test-dir ${PROJECT_BINARY_DIR} -L "^animface$" --no-tests=error)
set_tests_properties(hygiene.absent_data_is_skipped PROPERTIES LABELS hygiene
  PASS_REGULAR_EXPRESSION "[*][*][*]Skipped" FAIL_REGULAR_EXPRESSION "[*][*][*]Failed|Passed")

add_subdirectory(packaging)

# The viewer pages in a real browser (tests/viewer/test_viewer.py: pytest, Selenium, headless
# Chromium started and stopped by the test, on loopback), and the viewer benchmark's smoke run;
# both are skipped with the reason printed where Chromium or Selenium is missing.
if(NOT Python3_EXECUTABLE)
  find_package(Python3 COMPONENTS Interpreter)
endif()
if(Python3_EXECUTABLE)
  add_test(NAME viewer.browser
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
  set_tests_properties(viewer.browser PROPERTIES LABELS viewer TIMEOUT 900 SKIP_REGULAR_EXPRESSION "SKIPPED \\["
    ENVIRONMENT "OPTIMARK_CLI=$<TARGET_FILE:optimark_cli>;OPTIMARK_VIEWER_OUT=${CMAKE_CURRENT_BINARY_DIR}/viewer")
endif()

# Blender as a real client of the rig (tests/blender): Debian's blender imports the rig and a take
# with its own glTF importer, headless; skipped where blender is not installed.
if(Python3_EXECUTABLE)
  add_test(NAME blender.rig
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/blender/blender_rig.py $<TARGET_FILE:optimark_cli>
            ${CMAKE_CURRENT_BINARY_DIR}/blender)
  set_tests_properties(blender.rig PROPERTIES LABELS blender TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIPPED: ")
endif()

# The README's usage block names every option of every command, and only the tool's
# (tests/packaging/check_usage.py reads `optimark <command> --help`).
if(Python3_EXECUTABLE)
  add_test(NAME hygiene.readme_usage
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/packaging/check_usage.py ${PROJECT_SOURCE_DIR}/README.md
            $<TARGET_FILE:optimark_cli>)
  set_tests_properties(hygiene.readme_usage PROPERTIES LABELS "hygiene;cli")
endif()
