// Selection units, shared by the selectors (greedy.hpp, optimizer.hpp): a marker, or with
// symmetry a left/right pair chosen together (both or neither).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"

namespace optimark {

/// The units of a selection over `m` markers: when `symmetric`, the `pairs` in their order,
/// then every unpaired marker in index order; else every marker alone. A pair must be two
/// distinct markers in [0, m) that are in no other pair (invalid_input "select.pairs").
inline std::vector<std::vector<Index>> selection_units(Index m, const std::vector<std::pair<Index, Index>>& pairs,
                                                       bool symmetric) {
  std::vector<bool> paired(std::size_t(m), false);
  std::vector<std::vector<Index>> units;
  if (symmetric)
    for (const auto& p : pairs) {
      if (p.first < 0 || p.first >= m || p.second < 0 || p.second >= m || p.first == p.second ||
          paired[std::size_t(p.first)] || paired[std::size_t(p.second)])
        throw invalid_input("select.pairs", "pair (" + std::to_string(p.first) + ", " + std::to_string(p.second) +
                                                ") is not two distinct unpaired markers of the " + std::to_string(m));
      paired[std::size_t(p.first)] = paired[std::size_t(p.second)] = true;
      units.push_back({p.first, p.second});
    }
  for (Index j = 0; j < m; ++j)
    if (!paired[std::size_t(j)]) units.push_back({j});
  return units;
}

}  // namespace optimark
