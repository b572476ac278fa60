"""MarkerSelector: a scikit-learn-style face of the library's layout methods (select/registry.hpp).

Shaped like PySensors' SSPOR (fit, get_selected_sensors, reconstruction error): fit() chooses
n_markers markers through the method seam on the evaluation protocol's frames (every stride-th,
frames with a gap dropped, the first kept frame the rest pose), then fits the ridge map from
their displacements to every marker's on all those frames. predict() reconstructs every marker
from the chosen ones; score() is the protocol's cross-validated RMSE (each of `folds` contiguous
blocks reconstructed by a map fitted on the others), so on the fitted data it is the number
`optimark evaluate` reports as rmse_mm for the same method and K.
"""
from ._optimark import _select


class MarkerSelector:
    """Chooses n_markers markers of a dense capture.

    method: one of optimark.method_names(): seed, random, farthest, kmedoids, qr, greedy,
    variance, optimized (default: the inner cross-validated choice among the candidates, what
    `optimark layout --method optimized` lays out). fixed / forbidden: marker names that must /
    may not be chosen; min_spacing: no two chosen markers closer than this at rest (mm; 0 = none).
    Only methods that honour constraints accept them: variance, optimized.
    """

    def __init__(self, n_markers=20, method="optimized", fixed=(), forbidden=(), stride=5,
                 folds=5, ridge=1e-6, threads=None, min_spacing=0.0):
        self.n_markers = n_markers
        self.method = method
        self.fixed = fixed
        self.forbidden = forbidden
        self.min_spacing = min_spacing
        self.stride = stride
        self.folds = folds
        self.ridge = ridge
        self.threads = threads

    def fit(self, positions, names=None, regions=None):
        """Chooses the markers on `positions` (T, M, 3); returns self."""
        self._selection = _select(positions, names, regions, int(self.n_markers), self.method,
                                  list(self.fixed), list(self.forbidden), float(self.min_spacing),
                                  int(self.stride),
                                  int(self.folds), float(self.ridge), self.threads)
        self.selected_ = self._selection.selected          # names, in the method's order
        self.selected_indices_ = self._selection.indices   # indices into the fitted names
        self.note_ = self._selection.note
        return self

    def get_selected_markers(self):
        """The chosen marker names (PySensors: get_selected_sensors)."""
        self._check_fitted()
        return list(self.selected_)

    def predict(self, partial):
        """Every evaluated marker's positions (T, M, 3) from the chosen markers' (T, K, 3), in
        the order of selected_ (or a full (T, M, 3) array: its chosen columns are used)."""
        self._check_fitted()
        import numpy as np
        partial = np.asarray(partial)
        if partial.ndim == 3 and partial.shape[1] != len(self.selected_):
            partial = np.ascontiguousarray(partial[:, self.selected_indices_, :])
        return self._selection.predict(partial)

    def score(self, positions, names=None, regions=None):
        """Cross-validated linear RMSE (mm) of the chosen markers on `positions`."""
        self._check_fitted()
        return self._selection.score(positions, names, regions, self.threads)

    def _check_fitted(self):
        if not hasattr(self, "_selection"):
            raise ValueError("[optimark.python.not_fitted] call fit() first")

    def __repr__(self):
        return (f"MarkerSelector(n_markers={self.n_markers}, method={self.method!r}, "
                f"fixed={list(self.fixed)!r}, forbidden={list(self.forbidden)!r})")
