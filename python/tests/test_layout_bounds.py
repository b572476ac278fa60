"""examples/python/layout_bounds.py: its two bounds against hand-derived values, a naive fit, and
their ordering on a real evaluate JSON."""
import importlib.util
import math
import subprocess
import sys

import numpy as np
import pytest

import optimark
from conftest import SOURCE, read_json

SCRIPT = SOURCE / "examples" / "python" / "layout_bounds.py"
spec = importlib.util.spec_from_file_location("layout_bounds", SCRIPT)
lb = importlib.util.module_from_spec(spec)
spec.loader.exec_module(lb)


def test_selection_bound_by_hand():
    # 12 frames in 5 blocks: [0, 2, 4, 7, 9, 12), sizes 2, 2, 3, 2, 3; two markers.
    sizes = [2, 2, 3, 2, 3]
    assert [lb.fold_begin(12, 5)[b + 1] - lb.fold_begin(12, 5)[b] for b in range(5)] == sizes
    rows = {"a": {"rmse_mm_nested_per_block": [1, 3, 2, 5, 2]},
            "b": {"rmse_mm_nested_per_block": [2, 1, 4, 1, 3]},
            "c": {"rmse_mm_nested_per_block": [0, 0, 0, 0, 0]}}  # not among the methods asked
    bound, winners = lb.selection_bound(rows, ["a", "b"], sizes, 2)
    # least per block 1, 1, 2, 1, 2: SSE = e^2 n_b M = 4, 4, 24, 4, 24; RMSE = sqrt(60 / 24)
    assert bound == pytest.approx(math.sqrt(60 / 24), rel=1e-12)
    assert winners == ["a", "b", "a", "b", "a"]


def test_fold_error_is_the_ridge_fit_on_the_other_blocks():
    rng = np.random.default_rng(4)
    d = rng.normal(size=(40, 18)) @ rng.normal(size=(18, 18))  # 6 markers
    sel, ridge = [1, 4], 1e-3
    err = lb.FoldError(d, 10, 20, ridge)
    # naive: least squares with intercept and the protocol's relative ridge, fitted on the rest
    test = np.arange(10, 20)
    train = np.setdiff1d(np.arange(40), test)
    c = [3, 4, 5, 12, 13, 14]
    x, y = d[train][:, c], d[train]
    xc, yc = x - x.mean(0), y - y.mean(0)
    lam = ridge * np.trace(xc.T @ xc) / len(c)
    b = np.linalg.solve(xc.T @ xc + lam * np.eye(len(c)), xc.T @ yc)
    pred = (d[test][:, c] - x.mean(0)) @ b + y.mean(0)
    assert err(sel) == pytest.approx(((d[test] - pred) ** 2).sum(), rel=1e-9)


def test_bounds_on_an_evaluate_json(cli, tmp_path):
    pos, names, rate = optimark.synthesize_dense(24, 300, seed=5)
    capture = tmp_path / "dense.csv"
    optimark.write_capture(str(capture), pos, names, rate)
    out = tmp_path / "dense.json"
    cli("evaluate", "-q", "--input", capture, "--counts", "3,5", "--methods", "variance,qr,farthest",
        "--nested", "--json", out)
    res = subprocess.run([sys.executable, str(SCRIPT), "--json", str(out), "--capture", str(capture),
                          "--methods", "variance,qr,farthest", "--restarts", "2"], capture_output=True, text=True, check=True)
    assert "protocol check: variance K = 3" in res.stdout
    assert "peeking search, K = 5, fold 5 of 5" in res.stderr  # progress, on stderr only
    doc = read_json(out)
    table = lb.rows_by_count(doc)
    lines = [l.split() for l in res.stdout.splitlines() if l.split() and l.split()[0] in ("3", "5")]
    assert len(lines) == 2
    for l in lines:
        k, selection, peeking = int(l[0]), float(l[3]), float(l[5])
        best = min(r["rmse_mm_nested"] for r in table[k].values())
        assert peeking <= selection + 5e-4 <= best + 1e-3  # printed to 3 decimals


def test_refuses_a_json_of_another_capture(cli, tmp_path):
    pos, names, rate = optimark.synthesize_dense(24, 300, seed=5)
    capture = tmp_path / "dense.csv"
    optimark.write_capture(str(capture), pos, names, rate)
    out = tmp_path / "dense.json"
    cli("evaluate", "-q", "--input", capture, "--counts", "3", "--methods", "qr", "--nested", "--json", out)
    other = tmp_path / "other.csv"
    optimark.write_capture(str(other), pos[:, :20], names[:20], rate)
    res = subprocess.run([sys.executable, str(SCRIPT), "--json", str(out), "--capture", str(other)],
                         capture_output=True, text=True)
    assert res.returncode != 0 and "not the capture the JSON was made from" in res.stderr
