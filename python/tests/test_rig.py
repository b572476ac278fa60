"""optimark.fit_rig and Rig.drive: the CLI's rig description, numpy in and out, markers matched
by name, hand-derived driving, and errors with their ids."""
import json

import numpy as np
import pytest

import optimark


def small_capture():
    """Three markers over 40 frames: a and b move on their own, v = 2 a + 0.5 b (per axis)."""
    t = np.arange(40.0)
    a = np.stack([np.sin(0.3 * t), np.cos(0.2 * t), 0.1 * t], axis=1)
    b = np.stack([np.cos(0.5 * t), 0.3 * np.sin(0.7 * t), np.sin(0.11 * t)], axis=1)
    rest = {"a": [0, 0, 0], "b": [30, 0, 0], "v": [15, 10, 0]}
    moves = {"a": a, "b": b, "v": 2 * a + 0.5 * b}
    names = ["a", "b", "v"]
    pos = np.stack([np.asarray(rest[n]) + moves[n] for n in names], axis=1)
    return pos, names


def test_fit_rig_matches_the_cli_s_description(tmp_path, cli):
    layout_json, rig_json, rig_glb = tmp_path / "layout.json", tmp_path / "rig.json", tmp_path / "rig.glb"
    cli("layout", "--quiet", "--json", layout_json)
    cli("rig", "--quiet", "--layout", layout_json, "--max-markers", 4, "--out", rig_glb, "--json", rig_json)
    pos, names, rate = optimark.builtin_capture()
    lay = optimark.layout(pos, names)
    rig = optimark.fit_rig(pos, names, layout=lay, model="sparse", max_markers=4, rate=rate)
    mine, theirs = rig.info(), json.loads(rig_json.read_text())
    mine["fitted_on"]["source"] = theirs["fitted_on"]["source"]  # "numpy" against "built-in"
    assert mine == theirs
    assert rig.markers == lay.markers
    assert rig.rest.shape == (141, 3)
    assert rig.weights.shape == (3 * len(lay.markers), 3 * 141)
    # At most 4 markers per vertex: 36 coefficients a vertex at most.
    assert max(np.count_nonzero(rig.weights[:, 3 * v:3 * v + 3]) for v in range(141)) <= 36


def test_drive_by_name_is_rest_plus_the_fitted_map():
    pos, names = small_capture()
    rig = optimark.fit_rig(pos, names, layout=["a", "b"], model="linear", ridges=[1e-12])
    # v is exactly 2 a + 0.5 b: the map recovers it, and drives it from a performance whose
    # columns are in another order, with an extra marker.
    perf = np.ascontiguousarray(pos[:, [1, 2, 0], :] + 5.0)  # b, v, a, all moved by 5 mm
    out = rig.drive(perf, names=["b", "extra", "a"], rest_frame=3)
    assert out.shape == (40, 3, 3) and out.dtype == np.float64
    d_a, d_b = pos[:, 0] - pos[3, 0], pos[:, 1] - pos[3, 1]
    np.testing.assert_allclose(out[:, 2], rig.rest[2] + 2 * d_a + 0.5 * d_b + rig.offset[6:9], atol=1e-6)
    np.testing.assert_allclose(rig.offset[6:9], 0, atol=1e-6)
    # The same numbers on one thread or two (frames in blocks of 64).
    long = np.ascontiguousarray(np.concatenate([perf] * 4))
    assert np.array_equal(rig.drive(long, names=["b", "extra", "a"], threads=1),
                          rig.drive(long, names=["b", "extra", "a"], threads=2))
    # Without names, the rig's markers in its order.
    np.testing.assert_allclose(rig.drive(np.ascontiguousarray(pos[:, :2]), rest_frame=3), out, atol=1e-9)


def test_sparse_at_one_marker_and_errors():
    pos, names = small_capture()
    rig = optimark.fit_rig(pos, names, layout=["a", "b"], model="sparse", max_markers=1, ridges=[1e-12])
    w = rig.weights
    assert not w[3:6, 0:3].any() and np.allclose(w[0:3, 0:3], np.eye(3), atol=1e-9)  # vertex a = marker a alone
    with pytest.raises(ValueError, match=r"\[optimark.drive.missing_marker\].*'b'"):
        rig.drive(np.ascontiguousarray(pos[:, :1]), names=["a"])
    with pytest.raises(ValueError, match=r"\[optimark.python.names\]"):
        rig.drive(pos)
    with pytest.raises(ValueError, match=r"\[optimark.python.layout\]"):
        optimark.fit_rig(pos, names, layout=["a"], model="influence")
    with pytest.raises(ValueError, match=r"\[optimark.rig.model\]"):
        optimark.fit_rig(pos, names, layout=["a"], model="spline")
