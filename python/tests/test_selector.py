"""MarkerSelector: the seam's methods from Python; score() is evaluate's number."""
import json

import numpy as np
import pytest

import optimark


def test_score_matches_evaluate_cli(tmp_path, cli):
    out = tmp_path / "eval.json"
    cli("evaluate", "--quiet", "--methods", "qr,variance,optimized", "--counts", "6,10", "--json", out)
    rows = json.loads(out.read_text())["results"]
    pos, names, _ = optimark.builtin_capture()
    for row in rows:
        sel = optimark.MarkerSelector(n_markers=row["requested"], method=row["method"]).fit(pos, names)
        assert sel.selected_ == row["markers"], row["method"]
        assert sel.score(pos, names) == pytest.approx(row["rmse_mm"], rel=1e-12, abs=0)


def test_python_evaluate_rows_are_the_cli_s(tmp_path, cli):
    out = tmp_path / "eval.json"
    cli("evaluate", "--quiet", "--methods", "seed,random,kmedoids,optimized", "--counts", "6", "--draws", 3,
        "--nested", "--json", out)
    want = json.loads(out.read_text())
    pos, names, _ = optimark.builtin_capture()
    got = optimark.evaluate(pos, names, methods=["seed", "random", "kmedoids", "optimized"], counts=[6], draws=3,
                            nested=True)
    assert got["results"] == want["results"]
    assert got["recommended"] == want["recommended"]


def test_predict_reconstructs_every_marker():
    pos, names, _ = optimark.builtin_capture()
    sel = optimark.MarkerSelector(n_markers=15, method="variance").fit(pos, names)
    idx = sel.selected_indices_
    assert [names[i] for i in idx] == sel.selected_
    est = sel.predict(np.ascontiguousarray(pos[:, idx, :]))
    assert est.shape == pos.shape
    # The chosen markers reproduce themselves closely; the rest within a few mm on training frames.
    frames = np.arange(0, pos.shape[0], 5)
    ok = ~np.isnan(pos[frames]).any(axis=(1, 2))
    err = np.linalg.norm(est[frames][ok] - pos[frames][ok], axis=2)
    assert np.sqrt(np.mean(err ** 2)) < 2.0 * sel.score(pos, names)
    # A full array is accepted too: its chosen columns are used.
    np.testing.assert_array_equal(sel.predict(pos), est)


def test_fixed_and_forbidden():
    pos, names, _ = optimark.builtin_capture()
    fixed, forbidden = names[0], names[1]
    sel = optimark.MarkerSelector(n_markers=8, method="optimized", fixed=[fixed], forbidden=[forbidden])
    sel.fit(pos, names)
    assert fixed in sel.selected_ and forbidden not in sel.selected_
    assert len(sel.selected_) == 8


def test_min_spacing():
    pos, names, _ = optimark.builtin_capture()
    rest = pos[0]  # the built-in capture's first frame is complete: the rest pose
    def closest(selected):
        idx = [names.index(n) for n in selected]
        d = np.linalg.norm(rest[idx][:, None, :] - rest[idx][None, :, :], axis=2)
        return d[~np.eye(len(idx), dtype=bool)].min()
    free = optimark.MarkerSelector(n_markers=12, method="variance", stride=25).fit(pos, names)
    sel = optimark.MarkerSelector(n_markers=12, method="variance", stride=25, min_spacing=18).fit(pos, names)
    assert closest(free.selected_) < 18 <= closest(sel.selected_)
    rows = optimark.evaluate(pos, names, methods=["variance"], counts=[6], stride=25, min_spacing=18)["results"]
    assert rows[0]["min_spacing_mm"] == 18 and closest(rows[0]["markers"]) >= 18
    with pytest.raises(ValueError, match=r"\[optimark.select.min_spacing\]"):
        optimark.MarkerSelector(n_markers=40, method="variance", stride=25, min_spacing=200).fit(pos, names)
    with pytest.raises(ValueError, match=r"\[optimark.select.unsupported\]"):
        optimark.MarkerSelector(n_markers=6, method="qr", min_spacing=10).fit(pos, names)


def test_every_method_runs():
    pos, names, _ = optimark.builtin_capture()
    for method in optimark.method_names():
        if method == "greedy":
            continue  # minutes on 141 markers in the sanitizer-free suite too; covered by the C++ tests
        sel = optimark.MarkerSelector(n_markers=6, method=method).fit(pos, names)
        assert len(set(sel.selected_)) == len(sel.selected_) >= 6 or method == "seed"
        assert sel.score(pos, names) > 0
