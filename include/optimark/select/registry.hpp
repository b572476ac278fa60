// The built-in layout methods by name, for the CLI, the Python module and the evaluation:
//   seed, random, farthest, kmedoids, qr, greedy, variance (select/methods.hpp) and
//   optimized: InnerCvSelection (select/model_selection.hpp) over default_candidates().
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../layout.hpp"
#include "../regions.hpp"
#include "../types.hpp"
#include "greedy.hpp"
#include "method.hpp"
#include "methods.hpp"
#include "model_selection.hpp"
#include "optimizer.hpp"

namespace optimark {

/// What the registry's methods are built with.
struct MethodSettings {
  /// seed: the capture the evaluation data comes from (must outlive the method), its region
  /// map, the layout parameters (stride and target count are set per call); threads: the
  /// seed's covariance team and optimized's inner blocks (any count gives the same layouts).
  const Capture* capture = nullptr;
  RegionMap regions;
  LayoutParameters seed;
  int threads = 1;
  /// random: the draw's seed. default = 1.
  std::uint64_t random_seed = 1;
  /// greedy: its pairs and region rule.
  GreedyOptions greedy;
  /// variance: the conditioning ridge and the exchange passes.
  ConditionalVarianceOptions variance;
};

/// The candidates of `optimized`, in tie-break order: the conditional-variance optimiser, QR
/// pivoting, k-medoids and farthest-point sampling, each the best of the baselines somewhere in
/// docs/evaluation.md (together they hold the lowest nested error of every cell measured there).
/// Not candidates: greedy (never the best nested, and the slowest: about 15 s of the 34-41 s
/// that all eight methods take nested at 468 markers, docs/evaluation.md), the seed method
/// (never the best), random (an average, not a layout), a ten times stronger shrinkage of the
/// optimiser (ridge_relative 0.1: on the built-in capture its inner error was below the default
/// ridge's at 1 of 4 counts, K = 6, 1.163 against 1.184 mm, for a third more time).
/// (Templates over the settings type only so that the units that never build a method do not
/// compile the methods' decompositions: see BasicQrMethod.)
template <typename Settings = MethodSettings>
std::vector<std::shared_ptr<const LayoutMethod>> default_candidates(const Settings& s = {}) {
  return {std::make_shared<VarianceMethod>(s.variance), std::make_shared<QrMethod>(),
          std::make_shared<KMedoidsMethod>(), std::make_shared<FarthestMethod>()};
}

/// The built-in methods, in the order reports list them.
inline const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = {"seed",   "random", "farthest", "kmedoids",
                                                 "qr",     "greedy", "variance", "optimized"};
  return names;
}

/// The built-in method `name` (method_names()); invalid_input "select.unknown_method" otherwise.
template <typename Settings = MethodSettings>
std::unique_ptr<LayoutMethod> make_method(const std::string& name, const Settings& s = {}) {
  if (name == "seed") {
    if (!s.capture) throw invalid_input("select.seed", "the seed method needs the capture (MethodSettings::capture)");
    return std::make_unique<SeedMethod>(*s.capture, s.regions, s.seed, s.threads);
  }
  if (name == "random") return std::make_unique<RandomMethod>(s.random_seed);
  if (name == "farthest") return std::make_unique<FarthestMethod>();
  if (name == "kmedoids") return std::make_unique<KMedoidsMethod>();
  if (name == "qr") return std::make_unique<QrMethod>();
  if (name == "greedy") return std::make_unique<GreedyMethod>(s.greedy);
  if (name == "variance") return std::make_unique<VarianceMethod>(s.variance);
  if (name == "optimized") return std::make_unique<InnerCvSelection>(default_candidates(s), "optimized", 5, s.threads);
  std::string known;
  for (const auto& n : method_names()) known += (known.empty() ? "" : ", ") + n;
  throw invalid_input("select.unknown_method", "unknown method '" + name + "' (known: " + known + ")");
}

/// A method chosen by name and the constraints it is asked to keep: what `optimark layout
/// --method`, optimark.archive.layout and Python's MarkerSelector set up before they choose, in
/// one place so that the three agree.
struct MethodChoice {
  std::unique_ptr<LayoutMethod> method;
  SelectionConstraints constraints;
};

/// make_method(name, settings), and the constraints: markers that must be in the layout
/// (`fixed`) or may not (`forbidden`), no two closer than `min_spacing_mm` at rest (0 = no
/// rule), and one marker per region when K allows (`one_per_region`; the CLI's layout and the
/// archive keep it, MarkerSelector and evaluate do not unless asked). check_constraints
/// refuses a method that does not honour what is asked ("select.unsupported").
template <typename Settings = MethodSettings>
MethodChoice method_with_constraints(const std::string& name, const Settings& settings, std::vector<std::string> fixed,
                                     std::vector<std::string> forbidden, double min_spacing_mm,
                                     bool one_per_region = true) {
  MethodChoice c{make_method(name, settings), {}};
  c.constraints.fixed_names = std::move(fixed);
  c.constraints.forbidden_names = std::move(forbidden);
  c.constraints.min_spacing_mm = min_spacing_mm;
  c.constraints.one_per_region = one_per_region;
  check_constraints(*c.method, c.constraints);
  return c;
}

}  // namespace optimark
