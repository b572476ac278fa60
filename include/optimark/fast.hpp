// The fast paths: the same correlations and clusters as the core pipeline, sooner or in less
// memory. Each is tested equal to the reference it replaces.
//   fast/simd_covariance.hpp  the fused AVX-512 / AVX2 covariance kernel, run-time dispatch
//   fast/default_kernel.hpp   SimdCovariance as the default kernel of correlation()
//   fast/matrix_free.hpp      clustering without the M x M matrix (very dense captures)
//   fast/streaming.hpp        mergeable correlation accumulators (chunked, distributed)
#pragma once

#include "fast/default_kernel.hpp"
#include "fast/matrix_free.hpp"
#include "fast/simd_covariance.hpp"
#include "fast/streaming.hpp"
