# Tests: one doctest main compiled once; each folder under tests/ is one test binary
# (tests/core -> optimark_tests_core, ...), its files mirroring the headers they test.
# doctest's TEST_SUITE names become ctest labels.
find_package(doctest 2.4 REQUIRED)
include(${doctest_DIR}/doctest.cmake)

add_library(optimark_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(optimark_doctest_main PUBLIC doctest::doctest)

# Where the read-only shared data lives (../shared next to the source tree); tests skip,
# saying why, when it is absent.
get_filename_component(OPTIMARK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)

file(GLOB _suites LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(suite ${_suites})
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${suite} OR suite STREQUAL "packaging")
    continue()
  endif()
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/*.cpp)
  if(NOT _sources)
    continue()
  endif()
  set(target optimark_tests_${suite})
  add_executable(${target} ${_sources} $<TARGET_OBJECTS:optimark_doctest_main>)
  target_link_libraries(${target} PRIVATE optimark::optimark optimark_dev_flags
                        doctest::doctest nlohmann_json::nlohmann_json)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    OPTIMARK_SHARED_DIR="${OPTIMARK_SHARED_DIR}"
    OPTIMARK_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp_${suite}"
    OPTIMARK_CLI="$<TARGET_FILE:optimark_cli>")
  if(suite STREQUAL "cli")
    add_dependencies(${target} optimark_cli)  # the CLI suite runs the built tool
  endif()
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp_${suite})
  doctest_discover_tests(${target} ADD_LABELS 1 PROPERTIES TIMEOUT 300)
endforeach()

add_subdirectory(packaging)
