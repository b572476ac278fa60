// The machinery under the method's steps, not steps themselves:
//   support/memory.hpp     require_memory: a large allocation estimated and refused past the memory available
//   support/parallel.hpp   parallel_for: independent pieces of work on several threads, the same results for any count
//   support/allocator.hpp  tune_allocator: glibc keeps dense captures' large temporaries for reuse
// and, opt-in and so not included here (it needs its one instantiating file in the program):
//   support/svd_instance.hpp  the QR method's SVD compiled once per program, not once per file
#pragma once

#include "support/allocator.hpp"
#include "support/memory.hpp"
#include "support/parallel.hpp"
