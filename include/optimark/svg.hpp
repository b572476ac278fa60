// Pictures, plain SVG 1.1 with deterministic bytes:
//   svg/layout_svg.hpp     the layout on the face (the paper's figures 6 and 10)
//   svg/influence_svg.hpp  the region of main influence on a mesh (figure 11)
//   svg/eval_svg.hpp       reconstruction error against the marker count
//   svg/drawing.hpp        the pieces they share
#pragma once

#include "svg/drawing.hpp"
#include "svg/eval_svg.hpp"
#include "svg/influence_svg.hpp"
#include "svg/layout_svg.hpp"
