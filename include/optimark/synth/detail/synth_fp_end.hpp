// Restores the floating-point contraction setting saved by synth_fp_begin.hpp.
// Deliberately no include guard.
#if defined(__clang__)
#pragma float_control(pop)
#elif defined(__GNUC__)
#pragma GCC pop_options
#endif
