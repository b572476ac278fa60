"""optimark.correlation against numpy's definition, every kernel, in place and listwise."""
import numpy as np
import pytest

import optimark


def capture(t=300, m=12, seed=4):
    rng = np.random.default_rng(seed)
    base = rng.normal(size=(t, 3, 3)).cumsum(axis=0)
    mix = rng.normal(size=(3, m))
    pos = np.einsum("tak,km->tma", base, mix) + rng.normal(scale=0.3, size=(t, m, 3)) + 500.0
    return np.ascontiguousarray(pos)


def numpy_per_axis(pos):
    return [np.corrcoef(pos[:, :, a], rowvar=False) for a in range(3)]


@pytest.mark.parametrize("kernel", ["simd", "rank-update", "naive"])
def test_per_axis_is_pearson(kernel):
    pos = capture()
    got = optimark.correlation(pos, metric="per-axis", kernel=kernel)
    for g, want in zip(got, numpy_per_axis(pos)):
        np.testing.assert_allclose(g, want, rtol=0, atol=1e-12)


def test_sum_and_mean():
    pos = capture()
    want = sum(numpy_per_axis(pos))
    np.testing.assert_allclose(optimark.correlation(pos), want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(optimark.correlation(pos, metric="pearson-mean"), want / 3, rtol=0, atol=1e-12)


def test_in_place_layouts_agree():
    """C order, F order and the library's own view, all read in place, give one answer: the
    C-order read gathers the same values in the same order, so bit for bit."""
    pos = np.ascontiguousarray(capture())
    c = optimark.correlation(pos)
    f = optimark.correlation(np.asfortranarray(pos))
    cap = optimark.Capture(pos.shape[0], pos.shape[1])
    cap.positions[:] = pos
    v = optimark.correlation(cap.positions)
    assert np.array_equal(c, f)
    assert np.array_equal(v, c)
    # Frames two apart (a view of every other frame): read in place too, the same answer as a copy.
    assert np.array_equal(optimark.correlation(pos[::2].copy()), optimark.correlation(np.asfortranarray(pos[::2])))
    for threads in (1, 2):
        assert np.array_equal(optimark.correlation(pos, threads=threads, metric="per-axis")[1],
                              optimark.correlation(np.asfortranarray(pos), threads=threads, metric="per-axis")[1])
    assert np.array_equal(optimark.correlation(np.asfortranarray(pos), threads=1),
                          optimark.correlation(np.asfortranarray(pos), threads=2))


def test_gaps_drop_frames_listwise():
    pos = np.asfortranarray(capture())
    pos[10, 3, :] = np.nan
    pos[50, 0, 1] = np.nan
    keep = ~np.isnan(pos).any(axis=(1, 2))
    want = sum(numpy_per_axis(pos[keep]))
    np.testing.assert_allclose(optimark.correlation(pos), want, rtol=0, atol=1e-12)


def test_stride():
    pos = capture()
    np.testing.assert_allclose(optimark.correlation(pos, stride=3), sum(numpy_per_axis(pos[::3])),
                               rtol=0, atol=1e-12)


def test_float32():
    pos = capture().astype(np.float32)
    got = optimark.correlation(np.asfortranarray(pos))
    assert got.dtype == np.float32
    np.testing.assert_allclose(got, sum(numpy_per_axis(pos.astype(np.float64))), rtol=0, atol=2e-4)
