// The one definition of the SVD that <optimark/support/svd_instance.hpp> declares.
#define OPTIMARK_INSTANTIATE_SVD
#include <optimark/support/svd_instance.hpp>
