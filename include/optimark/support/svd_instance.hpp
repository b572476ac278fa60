// The QR method's SVD, Eigen::BDCSVD<Eigen::MatrixXd> (select/methods.hpp, BasicQrMethod, and
// select/baselines.hpp), compiled once per program instead of once per file. Included before
// the library, this header declares the decomposition explicitly instantiated elsewhere; one
// file of the program defines OPTIMARK_INSTANTIATE_SVD and includes it, which instantiates it
// there. Why: it is the largest piece of template code the library's callers compile (a test
// unity file that uses it: 62 s of clang 14 -O3 with this header, 73 s without; the
// instantiation alone, 14 s; GCC 12 spends 16-20 s on it even -fsyntax-only), and in a
// sanitizer build its one file can be optimised on its own (scripts/test's sanitizer stage
// compiles it at -O2). Optional: without it every file instantiates it as usual. optimark's
// own tool, tests, Python module and benchmarks link instances/svd_instance.cpp.
#pragma once

#include <Eigen/SVD>

#ifdef OPTIMARK_INSTANTIATE_SVD
template class Eigen::BDCSVD<Eigen::MatrixXd>;
#else
extern template class Eigen::BDCSVD<Eigen::MatrixXd>;
#endif
