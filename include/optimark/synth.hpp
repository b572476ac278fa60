// Synthetic captures, generated here (the repository ships no capture data):
//   synth/face.hpp   the built-in dense capture (synthesize_face), a small muscle model
//   synth/dense.hpp  large synthetic inputs for benchmarks and limits
#pragma once

#include "synth/dense.hpp"
#include "synth/face.hpp"
