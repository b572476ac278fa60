// The method seam: every way of choosing K markers sits behind one interface, so that the
// evaluation (plain and nested), `optimark layout --method NAME`, the Python module and a
// user's own method are run the same way.
//
//   class MyMethod : public optimark::LayoutMethod {
//    public:
//     std::string name() const override { return "mine"; }
//     optimark::ClusteredLayout choose(const optimark::EvaluationData& training, optimark::Index k,
//                                      const optimark::SelectionConstraints& c) const override {
//       std::vector<optimark::Index> sel = ...;           // K indices into training.markers
//       return optimark::with_clusters(training, sel);    // clusters by correlation
//     }
//   };
//
// The contract of choose(training, K, constraints):
//   - it looks at `training` alone (nested evaluation passes the training blocks of a fold,
//     eval/nested.hpp training_data, so the test block chooses nothing);
//   - it returns K markers as indices into training.markers (the same markers, in the same
//     order, for every fold) and their clusters: `owner` gives every evaluated marker a
//     position in `selected` (its region of influence);
//   - it is deterministic: the same training data and arguments give the same layout;
//   - when `constraints.restricts()` and the method cannot honour them, it is never asked:
//     check_constraints refuses the request first (invalid_input "select.unsupported").
// A method that shares work across several K on the same training data (a covariance, an
// SVD, a greedy path) overrides prepare(), which returns a LayoutChooser for that data; deriving
// from PreparedMethod, it need not write choose() too.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "constraints.hpp"
#include "../eval/influence_error.hpp"
#include "../eval/nested.hpp"
#include "../eval/protocol.hpp"

namespace optimark {

/// A method prepared on one training set: chooses K markers for any K.
class LayoutChooser {
 public:
  virtual ~LayoutChooser() = default;
  virtual ClusteredLayout choose(Index k) = 0;
  /// The layouts for every K of `counts`, in order. A chooser whose work per K is large and
  /// shared (model_selection.hpp) overrides it; the default calls choose(k) for each.
  virtual std::vector<ClusteredLayout> choose_all(const std::vector<Index>& counts) {
    std::vector<ClusteredLayout> out;
    for (Index k : counts) out.push_back(choose(k));
    return out;
  }
};

class LayoutMethod {
 public:
  virtual ~LayoutMethod() = default;

  /// The method's name as the CLI and the reports spell it (e.g. "qr").
  virtual std::string name() const = 0;

  /// K markers of `training` and their clusters (see the contract at the top).
  virtual ClusteredLayout choose(const EvaluationData& training, Index k,
                                 const SelectionConstraints& constraints) const = 0;

  /// Whether choose() honours SelectionConstraints that restrict() (fixed and forbidden
  /// markers, region minimums, pairs). default = false.
  virtual bool honours_constraints() const { return false; }

  /// Whether the layout depends on the motion. A method that does not (random, farthest-point
  /// on the rest pose) chooses the same layout in every fold, so its nested linear error is
  /// its plain one. default = true.
  virtual bool looks_at_motion() const { return true; }

  /// `training` prepared for several K; it must outlive the chooser. The default calls
  /// choose(training, k, constraints) for every K.
  virtual std::unique_ptr<LayoutChooser> prepare(const EvaluationData& training,
                                                 const SelectionConstraints& constraints) const {
    struct Each : LayoutChooser {
      const LayoutMethod& method;
      const EvaluationData& data;
      SelectionConstraints constraints;
      Each(const LayoutMethod& m, const EvaluationData& d, SelectionConstraints c)
          : method(m), data(d), constraints(std::move(c)) {}
      ClusteredLayout choose(Index k) override { return method.choose(data, k, constraints); }
    };
    return std::make_unique<Each>(*this, training, constraints);
  }
};

/// A method whose work lives in prepare() (a covariance, an SVD, a greedy path shared across
/// K): choose() prepares on the training data and chooses once.
class PreparedMethod : public LayoutMethod {
 public:
  ClusteredLayout choose(const EvaluationData& training, Index k,
                         const SelectionConstraints& constraints) const override {
    return prepare(training, constraints)->choose(k);
  }
  std::unique_ptr<LayoutChooser> prepare(const EvaluationData& training,
                                         const SelectionConstraints& constraints) const override = 0;
};

/// Refuses `constraints` that `method` cannot honour (invalid_input "select.unsupported").
inline void check_constraints(const LayoutMethod& method, const SelectionConstraints& constraints) {
  if (constraints.restricts() && !method.honours_constraints())
    throw invalid_input("select.unsupported",
                        "method '" + method.name() +
                            "' cannot honour fixed or forbidden markers, region minimums or left/right pairs; "
                            "use a method that does (optimized, variance)");
}

/// A layout whose clusters are each marker's most correlated layout marker on `training`
/// (assign_by_correlation: the method's step-9 rule, face-wide). For methods that choose
/// markers without clusters of their own.
inline ClusteredLayout with_clusters(const EvaluationData& training, std::vector<Index> selected) {
  ClusteredLayout l;
  l.owner = assign_by_correlation(training, selected);
  l.selected = std::move(selected);
  return l;
}

/// Checks what a method returned against the seam's contract (K distinct markers in range,
/// an owner per marker pointing into the layout); throws invalid_input "select.contract"
/// naming the method.
inline void check_layout(const LayoutMethod& method, const EvaluationData& d, Index k, const ClusteredLayout& l) {
  const auto fail = [&](const std::string& what) {
    return invalid_input("select.contract", "method '" + method.name() + "' at K = " + std::to_string(k) + ": " + what);
  };
  if (l.selected.empty()) throw fail("returned no marker");
  std::vector<bool> seen(std::size_t(d.marker_count()), false);
  for (Index j : l.selected) {
    if (j < 0 || j >= d.marker_count()) throw fail("marker index " + std::to_string(j) + " out of range");
    if (seen[std::size_t(j)]) throw fail("marker '" + d.markers[std::size_t(j)] + "' chosen twice");
    seen[std::size_t(j)] = true;
  }
  if (Index(l.owner.size()) != d.marker_count())
    throw fail("clusters for " + std::to_string(l.owner.size()) + " of " + std::to_string(d.marker_count()) +
               " markers");
  for (Index o : l.owner)
    if (o < 0 || o >= Index(l.selected.size())) throw fail("a marker's cluster is not a layout marker");
}

}  // namespace optimark
