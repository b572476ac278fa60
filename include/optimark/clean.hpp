// Cleaning a capture before method step 1: explicit, reported alternatives to the defaults.
//   clean/gap_fill.hpp   interpolate short gaps (linear or cubic Hermite)
//   clean/pairwise.hpp   pairwise-complete correlation instead of listwise deletion
//   clean/stabilize.hpp  rigid head stabilisation (Kabsch) and the automatic stable set
#pragma once

#include "clean/gap_fill.hpp"
#include "clean/pairwise.hpp"
#include "clean/stabilize.hpp"
