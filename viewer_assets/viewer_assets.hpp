// The viewer's scripts as the optimark tool and the Python module carry them: embedded at build
// time by embed.cmake (see CMakeLists.txt here), so that writing a page reads no file.
#pragma once

#include <optimark/html/assets.hpp>

namespace optimark {
namespace html {

/// three.js r111, OrbitControls and viewer.js. Throws invalid_input "html.no_three" in a build
/// made without Debian's libjs-three.
ViewerAssets embedded_viewer_assets();

}  // namespace html
}  // namespace optimark
