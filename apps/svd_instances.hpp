// The SVD of the QR method (select/methods.hpp, BasicQrMethod), compiled once for the tool in
// svd_instances.cpp: `layout` and `evaluate` include this header, which tells the compiler
// not to instantiate it there. Why: the tool builds as two unity files, one per core
// (apps/CMakeLists.txt), and this decomposition is the largest piece of template code the
// file of the method commands compiles; defined in the other file, the two take about as long
// (measured with clang 14: 101 s and 52 s before, 60 s and 71 s after).
#pragma once

#include <Eigen/SVD>

extern template class Eigen::BDCSVD<Eigen::MatrixXd>;
