// The 3D viewer: one self-contained HTML file per result, drawn by three.js (Debian's
// libjs-three, inlined), that opens from disk with no server:
//   html/frames.hpp          the moving capture quantised to 16 bits per axis, base64
//   html/assets.hpp          three.js, OrbitControls and the page's script (viewer.js)
//   html/page.hpp            the page's skeleton, the capture's markers and positions, a mesh
//   html/layout_page.hpp     a layout: clusters, layout markers, twins, the timeline
//   html/evaluate_page.hpp   an evaluation: each marker's held-out error by method and K
//   html/influence_page.hpp  influence weights as a heat map
// Needs nlohmann/json. Page::text(assets) gives the file.
#pragma once

#include "html/assets.hpp"
#include "html/evaluate_page.hpp"
#include "html/frames.hpp"
#include "html/influence_page.hpp"
#include "html/layout_page.hpp"
#include "html/page.hpp"
