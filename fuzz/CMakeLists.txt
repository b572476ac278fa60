# libFuzzer targets, one per reader, built with clang under ASan + UBSan (see README.md).
#
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DOPTIMARK_BUILD_FUZZERS=ON \
#         -DOPTIMARK_BUILD_TESTS=OFF -DOPTIMARK_BUILD_BENCHMARKS=OFF \
#         -DOPTIMARK_BUILD_EXAMPLES=OFF -DOPTIMARK_BUILD_APPS=OFF
#   cmake --build build-fuzz -j1 && ctest --test-dir build-fuzz -L fuzz
#
# Each target gets a ctest test (label `fuzz`) that runs it for OPTIMARK_FUZZ_SECONDS on a
# fresh corpus folder in the build tree, seeded from fuzz/seeds/<target>/ and, where there
# are real files of the format, from ../shared/data (read in place, never copied).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OPTIMARK_BUILD_FUZZERS needs clang (libFuzzer): configure a separate build "
                      "directory with -DCMAKE_CXX_COMPILER=clang++ (found ${CMAKE_CXX_COMPILER_ID})")
endif()

find_package(nlohmann_json 3.10 REQUIRED)  # the regions JSON reader; tinygltf parses with it

set(OPTIMARK_FUZZ_SECONDS 25 CACHE STRING "Seconds each fuzz target runs in the ctest smoke run")
set(OPTIMARK_FUZZ_MAX_LEN 65536 CACHE STRING "libFuzzer -max_len (the Maya seeds are 2-4 MB: they are cut)")

get_filename_component(_optimark_shared "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

# target name -> real files of its format under ../shared/data ("" = none)
set(_fuzz_targets c3d trc csv maya_ascii regions_json obj gltf rig input_statistics)
set(_fuzz_shared_c3d "c3d-samples")
set(_fuzz_shared_maya_ascii "animface-mocap")

foreach(name ${_fuzz_targets})
  set(target optimark_fuzz_${name})
  add_executable(${target} fuzz_${name}.cpp)
  target_link_libraries(${target} PRIVATE optimark::optimark)
  if(name STREQUAL "regions_json" OR name STREQUAL "gltf" OR name STREQUAL "rig")
    target_link_libraries(${target} PRIVATE nlohmann_json::nlohmann_json)
  endif()
  # -UNDEBUG keeps assert() and eigen_assert() on whatever CMAKE_BUILD_TYPE says.
  target_compile_options(${target} PRIVATE -g -O1 -fno-omit-frame-pointer -UNDEBUG
                         -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)

  set(seeds "${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name}")
  if(_fuzz_shared_${name})
    list(APPEND seeds "${_optimark_shared}/${_fuzz_shared_${name}}")
  endif()
  set(dict "${CMAKE_CURRENT_SOURCE_DIR}/dicts/${name}.dict")
  if(NOT EXISTS "${dict}")
    set(dict "")
  endif()
  string(REPLACE ";" "|" seeds_arg "${seeds}")
  add_test(NAME fuzz_${name}
           COMMAND ${CMAKE_COMMAND}
                   -DFUZZER=$<TARGET_FILE:${target}>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/run_${name}
                   -DSEEDS=${seeds_arg}
                   -DDICT=${dict}
                   -DSECONDS=${OPTIMARK_FUZZ_SECONDS}
                   -DMAX_LEN=${OPTIMARK_FUZZ_MAX_LEN}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  math(EXPR _timeout "${OPTIMARK_FUZZ_SECONDS} * 4 + 120")
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT ${_timeout})
endforeach()
