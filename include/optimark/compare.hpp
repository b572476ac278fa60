// Evidence, stage 3 of 3: methods side by side. Each method of select/ at several K, judged by
// eval/, plain and nested, and the recommendation:
//   compare/comparison.hpp  MethodComparison: one method's rows at every K; random's draws
//   compare/evaluation.hpp  the whole comparison `optimark evaluate` reports (evaluate_methods)
#pragma once

#include "compare/comparison.hpp"
#include "compare/evaluation.hpp"
