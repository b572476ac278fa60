// The explicit instantiations svd_instances.hpp declares.
#include <Eigen/SVD>

template class Eigen::BDCSVD<Eigen::MatrixXd>;
