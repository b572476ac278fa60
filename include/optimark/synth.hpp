// Synthetic captures, generated here (the repository ships no capture data):
//   synth/face.hpp     the built-in dense capture (synthesize_face), a small muscle model
//   synth/dense.hpp    large synthetic inputs for benchmarks and limits
//   synth/face_4d.hpp  dense captures with a real 4D face's statistics (few broad modes)
#pragma once

#include "synth/dense.hpp"
#include "synth/face.hpp"
#include "synth/face_4d.hpp"
