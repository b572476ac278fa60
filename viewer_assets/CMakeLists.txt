# optimark_viewer_assets: the viewer page's scripts compiled into a small library, for the tool
# and the Python module (viewer_assets.hpp). three.js is Debian's libjs-three (r111): its
# minified build and the OrbitControls of its examples. Without it the tool still builds and
# --html refuses with html.no_three.
find_path(OPTIMARK_THREE_DIR three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH
          DOC "libjs-three's folder (three.min.js, examples/js/controls/OrbitControls.js)")
set(_three "${OPTIMARK_THREE_DIR}")
if(NOT _three OR NOT EXISTS "${_three}/examples/js/controls/OrbitControls.js")
  message(STATUS "optimark: three.js (Debian libjs-three) not found; the tools' --html refuses")
  set(_three "")
  set(_deps "")
else()
  set(_deps "${_three}/three.min.js" "${_three}/examples/js/controls/OrbitControls.js")
endif()
set(_viewer_js "${PROJECT_SOURCE_DIR}/include/optimark/html/viewer.js")
set(_out "${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp")
add_custom_command(OUTPUT ${_out}
  COMMAND ${CMAKE_COMMAND} -DVIEWER_JS=${_viewer_js} -DTHREE_DIR=${_three} -DOUT=${_out}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake ${_viewer_js} ${_deps}
  COMMENT "Embedding the viewer's scripts (three.js, viewer.js)")
add_library(optimark_viewer_assets STATIC ${_out})
target_include_directories(optimark_viewer_assets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(optimark_viewer_assets PUBLIC optimark::optimark)
set_target_properties(optimark_viewer_assets PROPERTIES POSITION_INDEPENDENT_CODE ON)
