# Packaging tests: a consumer built against the installed package (find_package), and one
# that pulls the source tree in with add_subdirectory. Their COSTs (about their seconds here)
# start the longest tests first where ctest has no timings of its own yet, as on a fresh clone
# (started where their numbers put them, pip_install ran alone for the last 127 s of stage 1).
# Both use the build's own compiler: left to CMake's default (c++, GCC) each took about 380 s
# of the suite's 2 cores compiling the umbrella header; GCC's compile of it is
# packaging.find_package_gcc's job alone. The build folders are named by compiler: a
# consumer's cache from another compiler would be discarded with the options given here.
set(_pkg ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME packaging.install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${_pkg}/prefix)
set_tests_properties(packaging.install PROPERTIES FIXTURES_SETUP optimark_installed LABELS packaging)

add_test(NAME packaging.find_package
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
    ${CMAKE_CURRENT_SOURCE_DIR}/find_package ${_pkg}/find_package_${CMAKE_CXX_COMPILER_ID}
    --build-generator ${CMAKE_GENERATOR}
    --build-options -DCMAKE_PREFIX_PATH=${_pkg}/prefix -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    --test-command consumer)
set_tests_properties(packaging.find_package PROPERTIES FIXTURES_REQUIRED optimark_installed
  LABELS packaging COST 25)

# The build uses clang when it is installed (scripts/setup: it compiles this library in about
# 60 % of GCC's time); downstream projects also build with GCC, so the same consumer, which
# includes every public header through optimark.hpp, is built with g++ too.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  find_program(OPTIMARK_GCC_CXX NAMES g++ DOC "GCC, for the packaging consumer built with it")
  if(OPTIMARK_GCC_CXX)
    add_test(NAME packaging.find_package_gcc
      COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
        ${CMAKE_CURRENT_SOURCE_DIR}/find_package ${_pkg}/find_package_gcc
        --build-generator ${CMAKE_GENERATOR}
        --build-options -DCMAKE_PREFIX_PATH=${_pkg}/prefix -DCMAKE_CXX_COMPILER=${OPTIMARK_GCC_CXX}
                        -DCMAKE_CXX_FLAGS=-Wall\ -Wextra\ -Werror
        --test-command consumer)
    set_tests_properties(packaging.find_package_gcc PROPERTIES FIXTURES_REQUIRED optimark_installed
      LABELS packaging COST 150)
  endif()
endif()

add_test(NAME packaging.add_subdirectory
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
    ${CMAKE_CURRENT_SOURCE_DIR}/add_subdirectory ${_pkg}/add_subdirectory_${CMAKE_CXX_COMPILER_ID}
    --build-generator ${CMAKE_GENERATOR}
    --build-options -DOPTIMARK_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    --test-command consumer)
set_tests_properties(packaging.add_subdirectory PROPERTIES LABELS packaging COST 30)

# Header hygiene: every public header compiles on its own (it includes what it uses), and no
# header includes a later stage's (check_stages.py; the stage order is optimark.hpp's).
# Compiled with clang when it is installed: it parses these Eigen-heavy headers several times
# faster than GCC (the whole set: 165 s of CPU against 1800 s), and with the same libstdc++ it
# proves the same thing, that each header includes what it uses. GCC compiles every header
# through optimark.hpp in packaging.find_package_gcc (or in the whole build, when it is GCC's).
get_target_property(_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
find_program(OPTIMARK_HYGIENE_CXX NAMES clang++ clang++-14 DOC "compiler of the header-alone tests")
if(NOT OPTIMARK_HYGIENE_CXX)
  set(OPTIMARK_HYGIENE_CXX ${CMAKE_CXX_COMPILER})
endif()
file(GLOB_RECURSE _public_headers RELATIVE ${PROJECT_SOURCE_DIR}/include
     ${PROJECT_SOURCE_DIR}/include/optimark/*.hpp)
# Not compiled alone again: the umbrella headers that optimark.hpp includes and that hold
# nothing but #include lines (fast.hpp, clean.hpp, rig.hpp, eval.hpp, select.hpp, compare.hpp).
# Each of their headers compiles alone here, and optimark.hpp, which includes them all, compiles
# alone here too, so each such umbrella compiling alone only repeated that (about 50 s of the
# suite's CPU). io.hpp, svg.hpp, html.hpp and synth.hpp are not in optimark.hpp: still compiled.
set(_covered_umbrellas)
file(STRINGS ${PROJECT_SOURCE_DIR}/include/optimark/optimark.hpp _top_includes REGEX "^#include \"[a-z_]+[.]hpp\"")
foreach(line ${_top_includes})
  string(REGEX REPLACE "^#include \"([a-z_]+[.]hpp)\".*" "\\1" _inc "${line}")
  # Code-free: no line but comments, preprocessor lines and blanks.
  file(STRINGS ${PROJECT_SOURCE_DIR}/include/optimark/${_inc} _code REGEX "^[ \t]*[^ \t/#]")
  if(NOT _code)
    list(APPEND _covered_umbrellas optimark/${_inc})
  endif()
endforeach()
foreach(h ${_public_headers})
  if(h MATCHES "/detail/" OR h IN_LIST _covered_umbrellas)
    continue()
  endif()
  string(REGEX REPLACE "[/.]" "_" _name "${h}")
  set(_src ${CMAKE_CURRENT_BINARY_DIR}/header_alone/${_name}.cpp)
  file(WRITE ${_src}.in "#include <${h}>\n#include <${h}>  // and twice: the include guard\n")
  configure_file(${_src}.in ${_src} COPYONLY)
  add_test(NAME packaging.header_alone.${h}
    COMMAND ${OPTIMARK_HYGIENE_CXX} -std=c++17 -fsyntax-only -Wall -Wextra -Werror
            -I${PROJECT_SOURCE_DIR}/include -I${_eigen_include} ${_src})
  set_tests_properties(packaging.header_alone.${h} PROPERTIES LABELS "packaging;hygiene")
endforeach()
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME packaging.stage_order
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_stages.py ${PROJECT_SOURCE_DIR}/include)
  set_tests_properties(packaging.stage_order PROPERTIES LABELS "packaging;hygiene")
endif()
