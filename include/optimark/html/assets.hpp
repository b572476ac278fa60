// What a viewer page inlines besides its data: three.js and its OrbitControls (Debian's
// libjs-three, r111: /usr/share/javascript/three) and the page's own script (viewer.js, next to
// this header). Rendering is three.js's; optimark writes no WebGL of its own.
//
// The optimark tool and the Python module embed all three at build time (viewer_assets/embed.cmake
// makes embedded_viewer_assets()), so that they need no file at run time. A program that
// includes the library alone reads them with read_viewer_assets().
#pragma once

#include <fstream>
#include <sstream>
#include <string>

#include "../errors.hpp"

namespace optimark {
namespace html {

struct ViewerAssets {
  std::string three_js;           // three.min.js
  std::string orbit_controls_js;  // examples/js/controls/OrbitControls.js
  std::string viewer_js;          // html/viewer.js
  std::string three_origin;       // where three.js came from, for the page's credits
};

namespace detail {
inline std::string read_text(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw invalid_input("html.assets", "cannot read " + what + " at '" + path +
                                           "' (three.js comes from Debian's libjs-three: apt-get install libjs-three)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
/// The folder of this header, where viewer.js sits (in the source tree and once installed).
inline std::string this_folder() {
  const std::string f = __FILE__;
  const auto slash = f.find_last_of("/\\");
  return slash == std::string::npos ? std::string(".") : f.substr(0, slash);
}
}  // namespace detail

/// three.js from `three_dir` (default: Debian's libjs-three) and viewer.js from `viewer_dir`
/// (default: the folder of this header). Throws invalid_input "html.assets" naming a missing file.
inline ViewerAssets read_viewer_assets(const std::string& three_dir = "/usr/share/javascript/three",
                                       const std::string& viewer_dir = detail::this_folder()) {
  ViewerAssets a;
  a.three_js = detail::read_text(three_dir + "/three.min.js", "three.js");
  a.orbit_controls_js = detail::read_text(three_dir + "/examples/js/controls/OrbitControls.js", "three.js's OrbitControls");
  a.viewer_js = detail::read_text(viewer_dir + "/viewer.js", "the viewer's script");
  a.three_origin = three_dir;
  return a;
}

}  // namespace html
}  // namespace optimark
