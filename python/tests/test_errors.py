"""Wrong shapes, dtypes, layouts and names: a clear ValueError with a stable id, never a crash."""
import numpy as np
import pytest

import optimark


def positions(t=30, m=6):
    rng = np.random.default_rng(1)
    return rng.normal(size=(t, m, 3)).cumsum(axis=0)


def test_two_dimensional_array_refused():
    with pytest.raises(ValueError, match=r"\[optimark\.python\.shape\].*\(frames, markers, 3\)"):
        optimark.layout(np.zeros((30, 18)))
    with pytest.raises(ValueError, match=r"\[optimark\.python\.shape\]"):
        optimark.correlation(np.zeros((30, 6, 2)))


def test_int_array_refused():
    with pytest.raises(ValueError, match=r"\[optimark\.python\.dtype\].*float64 or float32"):
        optimark.layout(np.zeros((30, 6, 3), dtype=np.int64))
    with pytest.raises(ValueError, match=r"\[optimark\.python\.dtype\]"):
        optimark.correlation(np.zeros((30, 6, 3), dtype=np.int32))


def test_non_contiguous_view_refused():
    p = positions(60)
    with pytest.raises(ValueError, match=r"\[optimark\.python\.layout\].*ascontiguousarray"):
        optimark.layout(p[::2])
    with pytest.raises(ValueError, match=r"\[optimark\.python\.layout\]"):
        optimark.MarkerSelector(3).fit(p[:, ::2, :])
    optimark.layout(np.ascontiguousarray(p[::2]), stride=1)  # the explicit copy is fine
    optimark.layout(np.array(optimark.builtin_capture()[0]))  # dense in the library's axis order too


def test_names_must_match_columns():
    with pytest.raises(ValueError, match=r"\[optimark\.python\.names\] 5 names for 6 markers"):
        optimark.layout(positions(), [f"n{j}" for j in range(5)])


def test_library_errors_keep_their_ids():
    with pytest.raises(ValueError, match=r"\[optimark\.region\.too_few_frames\]"):
        optimark.layout(positions(t=1), stride=1)
    with pytest.raises(ValueError, match=r"\[optimark\.capture\.duplicate_name\]"):
        optimark.layout(positions(m=2), ["a", "a"])
    with pytest.raises(ValueError, match=r"\[optimark\.parameters\.stride\]"):
        optimark.layout(positions(), stride=0)
    with pytest.raises(ValueError, match=r"\[optimark\.select\.unknown_method\]"):
        optimark.MarkerSelector(3, method="magic").fit(positions())
    with pytest.raises(ValueError, match=r"\[optimark\.select\.unsupported\]"):
        optimark.MarkerSelector(3, method="qr", fixed=["M0"]).fit(positions())
    with pytest.raises(ValueError, match=r"\[optimark\.python\.not_fitted\]"):
        optimark.MarkerSelector(3).score(positions())
    with pytest.raises(ValueError, match=r"\[optimark\.python\.threads\]"):
        optimark.correlation(positions(), threads=0)
