# optimark_svd_instance: Eigen::BDCSVD<Eigen::MatrixXd> compiled once for the tool, the tests,
# the Python module and the benchmarks, which include <optimark/support/svd_instance.hpp>
# (its extern declaration) first; see that header for why. Position-independent: the Python
# module links it too.
add_library(optimark_svd_instance STATIC svd_instance.cpp)
target_link_libraries(optimark_svd_instance PUBLIC optimark::optimark PRIVATE optimark_dev_flags)
set_target_properties(optimark_svd_instance PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Extra flags for this file alone. scripts/test's sanitizer stage passes -O2 (the rest of that
# build is -O1): the sanitized tool's `evaluate` in its CLI test took 28.3 s with it against
# 56.9 s without (scripts/test has the numbers). Third-party code; it stays instrumented.
set(OPTIMARK_SVD_INSTANCE_OPTIONS "" CACHE STRING "Extra compile options for instances/svd_instance.cpp (e.g. -O2)")
if(OPTIMARK_SVD_INSTANCE_OPTIONS)
  separate_arguments(_svd_options UNIX_COMMAND "${OPTIMARK_SVD_INSTANCE_OPTIONS}")
  target_compile_options(optimark_svd_instance PRIVATE ${_svd_options})
endif()
