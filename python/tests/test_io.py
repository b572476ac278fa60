"""Readers and writers: every format round-trips through Python, real files read as the CLI reads them."""
import numpy as np
import pytest

import optimark


def small_capture():
    rng = np.random.default_rng(7)
    t, m = 40, 5
    pos = 100.0 + np.cumsum(rng.normal(size=(t, m, 3)), axis=0)
    pos[3, 2, :] = np.nan  # a gap
    return pos, [f"mk{j}" for j in range(m)]


@pytest.mark.parametrize("ext", ["csv", "trc", "c3d"])
def test_round_trip_every_writer(tmp_path, ext):
    pos, names = small_capture()
    path = tmp_path / f"take.{ext}"
    optimark.write_capture(str(path), pos, names, rate=120.0)
    back, back_names, rate = optimark.read_capture(str(path))
    assert back_names == names
    assert rate == pytest.approx(120.0)
    assert back.shape == pos.shape
    assert np.array_equal(np.isnan(back), np.isnan(pos))
    # C3D stores float32 coordinates; the text formats keep what they print.
    tol = 1e-3 if ext == "c3d" else 1e-6
    np.testing.assert_allclose(back[~np.isnan(back)], pos[~np.isnan(pos)], rtol=0, atol=tol)


def test_maya_ascii_reads_as_the_cli_converts(tmp_path, animface, cli):
    take = animface("NoseMoCap.ma")
    pos, names, rate = optimark.read_capture(str(take))
    assert pos.ndim == 3 and pos.shape[1] == len(names) and pos.shape[2] == 3
    csv = tmp_path / "nose.csv"
    cli("convert", "--input", take, "--out", csv)
    back, back_names, back_rate = optimark.read_capture(str(csv))
    assert back_names == names and back_rate == pytest.approx(rate)
    np.testing.assert_allclose(back, pos, rtol=0, atol=1e-6)
    # ... and a Maya take written back out by Python reads the same.
    out = tmp_path / "nose_again.trc"
    optimark.write_capture(str(out), pos, names, rate)
    again, _, _ = optimark.read_capture(str(out))
    np.testing.assert_allclose(again, pos, rtol=0, atol=1e-6)


def test_real_c3d_matches_its_truth(c3d_sample):
    import json
    path = c3d_sample("Vicon.c3d")
    pos, names, rate = optimark.read_capture(str(path))
    truth = json.loads(open(str(path) + ".truth.json").read())
    assert rate == pytest.approx(truth["frame_rate"])
    assert pos.shape == (truth["n_frames"], truth["n_points"], 3)
    # Invalid samples are gaps (NaN), per point as the independent reading counted them.
    assert list(np.isnan(pos[:, :, 0]).sum(axis=0)) == truth["invalid_count_per_point"]
    assert np.nansum(pos) == pytest.approx(truth["valid_xyz_sum"], rel=1e-9)


def test_read_errors_carry_ids(tmp_path):
    with pytest.raises(OSError, match=r"\[optimark\.io\]"):
        optimark.read_capture(str(tmp_path / "absent.c3d"))
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(b"\x02\x50" + b"\x00" * 10)
    with pytest.raises(ValueError, match=r"\[optimark\.c3d\.[a-z_]+\]"):
        optimark.read_capture(str(bad))
    with pytest.raises(ValueError, match=r"\[optimark\.io\.unknown_format\]"):
        optimark.write_capture(str(tmp_path / "x.xyz"), np.zeros((3, 1, 3)), ["a"])


def test_positions_view_is_in_place():
    pos, names, rate = optimark.builtin_capture()
    assert isinstance(pos.base, optimark.Capture)
    assert pos.base.names == names
    # The library's memory: column 3m + a of a column-major [T, 3M] matrix.
    assert pos.strides == (8, 3 * pos.shape[0] * 8, pos.shape[0] * 8)
    cap = optimark.Capture(4, 2, ["a", "b"])
    view = cap.positions
    view[:] = 1.0
    assert np.all(cap.positions == 1.0)
