cmake_minimum_required(VERSION 3.21)  # PROJECT_IS_TOP_LEVEL

# The version is written once, in include/optimark/version.hpp.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/optimark/version.hpp" _optimark_version_hpp)
foreach(part MAJOR MINOR PATCH)
  string(REGEX MATCH "OPTIMARK_VERSION_${part} ([0-9]+)" _ "${_optimark_version_hpp}")
  set(_optimark_${part} "${CMAKE_MATCH_1}")
endforeach()

project(optimark
  VERSION ${_optimark_MAJOR}.${_optimark_MINOR}.${_optimark_PATCH}
  DESCRIPTION "Optimized facial motion-capture marker layouts from dense captures"
  LANGUAGES CXX)

option(OPTIMARK_BUILD_TESTS "Build optimark's tests" ${PROJECT_IS_TOP_LEVEL})
option(OPTIMARK_BUILD_BENCHMARKS "Build optimark's benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(OPTIMARK_BUILD_EXAMPLES "Build optimark's examples" ${PROJECT_IS_TOP_LEVEL})
option(OPTIMARK_BUILD_APPS "Build the optimark command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(OPTIMARK_INSTALL "Generate optimark's install rules" ${PROJECT_IS_TOP_LEVEL})
option(OPTIMARK_NATIVE "Compile our own tests, tools and benchmarks with -march=native" ON)
option(OPTIMARK_BUILD_PYTHON "Build the Python module (python/) when pybind11 is found (Debian pybind11-dev)"
       ${PROJECT_IS_TOP_LEVEL})
option(OPTIMARK_BUILD_FUZZERS "Build the libFuzzer targets (clang only; see fuzz/README.md)" OFF)

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# ---- the library: header-only -------------------------------------------------------------
add_library(optimark INTERFACE)
add_library(optimark::optimark ALIAS optimark)
target_compile_features(optimark INTERFACE cxx_std_17)
target_include_directories(optimark INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(optimark INTERFACE Eigen3::Eigen)
# Optional: clean/stabilize.hpp's nearest-neighbour search uses nanoflann (Debian
# libnanoflann-dev, header-only) when <nanoflann.hpp> is found, else a brute-force search that
# gives the same stable set, slower on very dense captures (see the header).
find_package(nanoflann 1.4 QUIET)
set(OPTIMARK_WITH_NANOFLANN ${nanoflann_FOUND})
if(OPTIMARK_WITH_NANOFLANN)
  target_link_libraries(optimark INTERFACE nanoflann::nanoflann)
else()
  set(OPTIMARK_WITH_NANOFLANN OFF)
  message(STATUS "optimark: nanoflann not found; automatic stabilisation uses a brute-force neighbour search")
endif()

# Flags for our own targets only (never put on the INTERFACE target).
add_library(optimark_dev_flags INTERFACE)
target_compile_options(optimark_dev_flags INTERFACE -Wall -Wextra -Wpedantic
  # GCC 12 reports false positives inside its own AVX-512 intrinsics headers under Eigen.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
if(OPTIMARK_NATIVE)
  target_compile_options(optimark_dev_flags INTERFACE -march=native)
endif()

if(OPTIMARK_BUILD_TESTS OR OPTIMARK_BUILD_FUZZERS)
  enable_testing()  # before the examples and fuzzers, which add their own tests
endif()

if(OPTIMARK_BUILD_APPS OR OPTIMARK_BUILD_TESTS OR OPTIMARK_BUILD_PYTHON OR OPTIMARK_BUILD_BENCHMARKS)
  add_subdirectory(instances)  # the QR method's SVD, compiled once (support/svd_instance.hpp)
endif()
if(OPTIMARK_BUILD_APPS OR OPTIMARK_BUILD_TESTS OR OPTIMARK_BUILD_PYTHON)
  add_subdirectory(viewer_assets)  # three.js and viewer.js, embedded for --html and to_html()
endif()

if(OPTIMARK_BUILD_APPS OR OPTIMARK_BUILD_TESTS)
  # The CLI's JSON and argument parsing come from Debian's nlohmann-json3-dev and libcli11-dev.
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(CLI11 2.1 REQUIRED)
  add_subdirectory(apps)
endif()

if(OPTIMARK_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(OPTIMARK_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(OPTIMARK_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(OPTIMARK_BUILD_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG QUIET)
  find_package(nlohmann_json 3.10 QUIET)  # the module writes the reports' JSON
  if(pybind11_FOUND AND Python3_FOUND AND nlohmann_json_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "optimark: pybind11, the Python headers or nlohmann-json not found; the Python module is not built")
  endif()
endif()

if(OPTIMARK_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# ---- install + package config -------------------------------------------------------------
if(OPTIMARK_INSTALL)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS optimark EXPORT optimarkTargets)
  set(OPTIMARK_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/optimark)
  install(EXPORT optimarkTargets NAMESPACE optimark:: DESTINATION ${OPTIMARK_CMAKE_DIR})
  configure_package_config_file(cmake/optimarkConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/optimarkConfig.cmake INSTALL_DESTINATION ${OPTIMARK_CMAKE_DIR})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/optimarkConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/optimarkConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/optimarkConfigVersion.cmake
          DESTINATION ${OPTIMARK_CMAKE_DIR})
  install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/optimark)
  # The Blender add-on (File > Import > optimark layout), for Edit > Preferences > Add-ons > Install.
  install(FILES blender/optimark_layout.py DESTINATION ${CMAKE_INSTALL_DATADIR}/optimark/blender)
  if(OPTIMARK_BUILD_APPS)
    install(TARGETS optimark_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()
