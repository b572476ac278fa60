// What a layout must respect, as users have them (PySensors' fixed and forbidden sensors are
// the model): markers that must be in it, markers that may not be, per-region minimum counts,
// left/right pairs chosen whole, a minimum spacing between chosen markers. The optimiser (select/optimizer.hpp) honours all of them; the
// method seam (select/method.hpp) refuses a request a method cannot honour instead of ignoring it.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "../types.hpp"

namespace optimark {

/// Markers are named as in EvaluationData::markers or given by index into it (both lists are
/// used together).
struct SelectionConstraints {
  /// Markers that must be in the layout (e.g. the stabilisation markers). default = none.
  std::vector<std::string> fixed_names;
  std::vector<Index> fixed;
  /// Markers that may not be chosen (e.g. eyelid rims, the lip line). default = none.
  std::vector<std::string> forbidden_names;
  std::vector<Index> forbidden;
  /// Per region (EvaluationData::regions order): the least number of markers it must hold;
  /// size = [regions], or empty for the rule below. default = empty.
  std::vector<Index> region_minimum;
  /// With region_minimum empty: at least one marker per region when K allows. default = true.
  bool one_per_region = true;
  /// Left/right pairs as indices into EvaluationData::markers (rig/mirror.hpp's name pairs);
  /// with `symmetric` a pair is chosen whole or not at all. default = none, false.
  std::vector<std::pair<Index, Index>> pairs;
  bool symmetric = false;
  /// No two chosen markers closer than this at rest (EvaluationData::rest, mm): real markers are
  /// 2-4 mm dots that must sit about 10 mm apart to be told apart, where a dense mesh's vertices
  /// are 1-2 mm apart. Fixed markers must respect it too. default = 0 (none).
  double min_spacing_mm = 0;

  /// True when the request goes beyond "any K markers": fixed or forbidden markers, explicit
  /// region minimums, or pairs chosen whole. (one_per_region is a preference a method may
  /// drop for a small K, so it does not count.)
  bool restricts() const {
    return !fixed_names.empty() || !fixed.empty() || !forbidden_names.empty() || !forbidden.empty() ||
           !region_minimum.empty() || (symmetric && !pairs.empty()) || min_spacing_mm > 0;
  }
};

}  // namespace optimark
