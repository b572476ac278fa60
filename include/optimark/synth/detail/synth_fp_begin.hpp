// Turns off multiply-add contraction for the code that follows, until synth_fp_end.hpp.
//
// Why: the built-in capture promises byte-identical positions on every platform. IEEE 754
// rounds +, -, *, / and sqrt exactly, so a fixed sequence of those operations gives the same
// bits everywhere -- unless the compiler fuses a*b+c into one FMA instruction (GCC does so by
// default in GNU mode on FMA hardware, e.g. with -march=native; Clang does within an
// expression, always on AArch64). These pragmas keep the generator's arithmetic unfused
// without touching the includer's flags. MSVC does not contract unless /fp:contract or
// /fp:fast is given; x87-only (32-bit, no SSE2) targets are not supported.
//
// Deliberately no include guard: synth_fp_end.hpp must follow each inclusion.
#if defined(__clang__)
#pragma float_control(push)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
#elif defined(_MSC_VER)
#pragma fp_contract(off)
#endif
