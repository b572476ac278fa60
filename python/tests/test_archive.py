"""optimark.archive: leave-one-capture-out against its definition in numpy, the same JSON as the
CLI's on Dask's local scheduler and on a loopback LocalCluster (a worker killed mid-run too),
and bad captures refused naming the file."""
import json
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import optimark
import optimark.archive as archive

distributed = pytest.importorskip("distributed", reason="SKIPPED: python3-distributed is not installed")


def write_captures(folder, markers, frames, seeds, ext="csv"):
    """Synthetic captures of the same markers, one per seed (different faces and motion)."""
    paths = []
    for s in seeds:
        pos, names, _ = optimark.synthesize_dense(markers, frames, s)
        p = folder / f"actor{s}.{ext}"
        optimark.write_capture(str(p), pos, names)
        paths.append(str(p))
    return paths


def cli_json(cli, tmp_path, paths, *options):
    out = tmp_path / "cli.json"
    cli("evaluate", "--quiet", "--inputs", ",".join(paths), "--folds", "by-input", *options, "--json", out)
    return out.read_text()


def ridge_rmse(train, test, layout, ridge=1e-6):
    """The protocol's linear map from its definition (docs/evaluation.md, step 4b): least squares
    with an intercept and the relative ridge, fitted on `train` (N, M, 3) displacements of the
    layout markers to every marker's, tested on `test`; the RMSE of the 3D error (mm)."""
    x = train[:, layout, :].reshape(len(train), -1)
    y = train.reshape(len(train), -1)
    xm, ym = x.mean(0), y.mean(0)
    xc, yc = x - xm, y - ym
    lam = ridge * np.trace(xc.T @ xc) / x.shape[1]
    b = np.linalg.solve(xc.T @ xc + lam * np.eye(x.shape[1]), xc.T @ yc)
    pred = (test[:, layout, :].reshape(len(test), -1) - xm) @ b + ym
    err = np.linalg.norm((pred - test.reshape(len(test), -1)).reshape(len(test), -1, 3), axis=2)
    return float(np.sqrt(np.mean(err ** 2))), err.size


def test_by_input_against_numpy_definition(tmp_path, cli):
    paths = write_captures(tmp_path, 40, 30, [1, 2, 3])
    doc = json.loads(cli_json(cli, tmp_path, paths, "--stride", 1, "--methods", "farthest,variance",
                              "--counts", "4,8"))
    assert doc["protocol"]["folds"] == "by-input"
    assert [i["source"] for i in doc["inputs"]] == paths
    # Each capture's displacements from its own first frame (no gaps: every frame kept).
    disp = []
    for p in paths:
        pos, names, _ = optimark.read_capture(p)
        disp.append(pos - pos[0])
    index = {n: j for j, n in enumerate(names)}
    for row in doc["results"]:
        per = row["rmse_mm_nested_per_input"]
        assert [e["input"] for e in per] == paths
        sse = count = 0.0
        for c, fold_layout in enumerate(row["nested_layouts"]):
            train = np.concatenate([d for i, d in enumerate(disp) if i != c])
            rmse, n = ridge_rmse(train, disp[c], [index[m] for m in fold_layout])
            assert per[c]["rmse_mm"] == pytest.approx(rmse, rel=1e-6, abs=1e-9)
            sse += rmse ** 2 * n
            count += n
        assert row["rmse_mm_nested"] == pytest.approx(np.sqrt(sse / count), rel=1e-6)


def test_held_out_capture_chooses_nothing(tmp_path, cli):
    """The fold without capture 3 has the same layout whichever capture 3 is."""
    a = write_captures(tmp_path, 40, 30, [1, 2, 3])
    b = a[:2] + write_captures(tmp_path, 40, 30, [7])
    rows = [json.loads(cli_json(cli, tmp_path, p, "--stride", 1, "--methods", "variance,qr",
                                "--counts", "5"))["results"] for p in (a, b)]
    for ra, rb in zip(*rows):
        assert ra["nested_layouts"][2] == rb["nested_layouts"][2]
        assert ra["rmse_mm_nested_per_input"][2] != rb["rmse_mm_nested_per_input"][2]


def test_optimized_inner_folds_hold_out_captures(tmp_path, cli):
    """With at least 3 captures to choose on, optimized's inner folds are the captures; with 2,
    temporal blocks."""
    paths = write_captures(tmp_path, 30, 24, [1, 2, 3, 4])
    four = json.loads(cli_json(cli, tmp_path, paths, "--stride", 1, "--methods", "optimized", "--counts", "4"))
    assert "one capture held out at a time" in four["results"][0]["note"]
    notes = []
    for n in (3, 2):
        out = tmp_path / f"layout{n}.json"
        cli("layout", "--quiet", "--inputs", ",".join(paths[:n]), "--stride", 1, "--method", "optimized",
            "--target-count", 4, "--json", out)
        notes.append(json.loads(out.read_text())["parameters"]["method_note"])
    assert "one capture held out at a time" in notes[0]
    assert "inner cross-validation chose" in notes[1]


def animface_takes():
    from conftest import shared_file
    return [str(shared_file("animface-mocap", n))
            for n in ("CheeksMoCap.ma", "EyebrowsMoCap.ma", "JawMoCap.ma", "NoseMoCap.ma")]


@pytest.fixture
def local_cluster():
    """Two worker processes on loopback, stopped by the test."""
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None)
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_animface_json_is_the_cli_s_locally_and_on_a_cluster(tmp_path, cli, local_cluster):
    """Every method, K = 6, 10, 15, 20, nested, leave-one-take-out: the same bytes three ways."""
    takes = animface_takes()
    expected = cli_json(cli, tmp_path, takes, "--stabilize", "auto", "--counts", "6,10,15,20")
    local = archive.evaluate_json(takes, counts=[6, 10, 15, 20], stabilize="auto")
    assert local == expected
    assert archive.evaluate_json(takes, counts=[6, 10, 15, 20], stabilize="auto",
                                 client=local_cluster) == expected
    rows = archive.evaluate(takes, counts=[6, 10, 15, 20], stabilize="auto")
    assert rows == json.loads(expected)["results"]


def test_module_command_writes_the_cli_s_json(tmp_path, cli):
    paths = write_captures(tmp_path, 30, 20, [1, 2, 3])
    expected = cli_json(cli, tmp_path, paths, "--stride", 2, "--methods", "qr,greedy", "--counts", "3,5",
                        "--regions-by-prefix")
    out = tmp_path / "module.json"
    r = subprocess.run([sys.executable, "-m", "optimark.archive", "evaluate", "--inputs", ",".join(paths),
                        "--stride", "2", "--methods", "qr,greedy", "--counts", "3,5", "--regions-by-prefix",
                        "--folds", "by-input", "--nested", "--workers", "2", "--json", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert out.read_text() == expected
    assert "tasks done" in r.stderr  # the progress lines


def test_worker_killed_mid_run_gives_the_same_json(tmp_path, cli, local_cluster):
    paths = write_captures(tmp_path, 200, 40, [1, 2, 3, 4])
    opts = dict(methods=["qr", "variance", "optimized"], counts=[10, 20], stride=1)
    expected = cli_json(cli, tmp_path, paths, "--stride", 1, "--methods", "qr,variance,optimized",
                        "--counts", "10,20")
    pids = local_cluster.run(os.getpid)
    result = {}

    def run():
        try:
            result["text"] = archive.evaluate_json(paths, client=local_cluster, **opts)
        except BaseException as e:  # reported by the assertion below
            result["error"] = repr(e)
    thread = threading.Thread(target=run)
    thread.start()
    # Kill, by its pid, the worker that holds the most finished results (a capture's statistics
    # at least) while the run goes on, so that the scheduler must recompute what it lost.
    killed = None
    deadline = time.time() + 120
    while killed is None and time.time() < deadline and thread.is_alive():
        held = local_cluster.has_what()
        addr = max(held, key=lambda a: len(held[a]))
        # Not at the very first result: a kill then hung one loaded run (distributed 2022.12),
        # a peer's fetch of that result left waiting.
        if len(held[addr]) >= 3:
            os.kill(pids[addr], signal.SIGKILL)
            killed = addr
        time.sleep(0.05)
    thread.join(300)
    assert not thread.is_alive(), "the run did not finish within 300 s of the kill"
    assert killed is not None, "the run ended before a worker could be killed"
    assert "error" not in result, result.get("error")
    assert result["text"] == expected


def test_a_truncated_capture_is_named_and_nothing_is_written(tmp_path, cli):
    # C3D: a CSV row cut short is, by the reader's documented policy, missing trailing samples.
    paths = write_captures(tmp_path, 20, 20, [1, 2, 3, 4], ext="c3d")
    data = pathlib.Path(paths[2]).read_bytes()
    pathlib.Path(paths[2]).write_bytes(data[: len(data) * 2 // 3])  # the file cut in its frames
    with pytest.raises(ValueError, match="actor3.c3d"):
        archive.evaluate_json(paths, methods=["qr"], counts=[3], stride=1)
    out = tmp_path / "out.json"
    r = subprocess.run([sys.executable, "-m", "optimark.archive", "evaluate", "--inputs", ",".join(paths),
                        "--methods", "qr", "--counts", "3", "--stride", "1", "--json", str(out), "-q"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "actor3.c3d" in r.stderr and "Traceback" not in r.stderr
    assert not out.exists() and not list(tmp_path.glob("out.json.tmp*"))
    tool = os.environ["OPTIMARK_CLI"]
    r = subprocess.run([tool, "evaluate", "--inputs", ",".join(paths), "--folds", "by-input", "--methods", "qr",
                        "--counts", "3", "--stride", "1", "--json", str(out)], capture_output=True, text=True)
    assert r.returncode == 2 and "actor3.c3d" in r.stderr and not out.exists()


def test_pooled_layout_is_the_cli_s(tmp_path, cli):
    paths = write_captures(tmp_path, 40, 30, [1, 2, 3])
    out = tmp_path / "layout.json"
    cli("layout", "--quiet", "--inputs", ",".join(paths), "--stride", 1, "--method", "variance",
        "--target-count", 6, "--json", out)
    expected = [m["name"] for m in json.loads(out.read_text())["layout"]]
    got = archive.layout(paths, 6, method="variance", stride=1)
    assert sorted(got.selected_) == sorted(expected)
    assert json.loads(got.to_json())["parameters"]["inputs"][2]["source"] == paths[2]
    # Two captures pool too (the blocks are then temporal).
    assert len(archive.layout(paths[:2], 6, method="qr", stride=1).selected_) == 6


def test_low_rank_inputs_report_the_variance_kept(tmp_path, cli):
    paths = write_captures(tmp_path, 60, 30, [1, 2, 3])
    opts = ("--stride", 1, "--methods", "qr", "--counts", 4)
    low = cli_json(cli, tmp_path, paths, *opts, "--input-rank", 5)
    doc = json.loads(low)
    assert all(i["rank"] == 5 and 0 < i["variance_kept"] < 1 for i in doc["inputs"])
    # Made on the workers, the same bytes.
    assert archive.evaluate_json(paths, methods=["qr"], counts=[4], stride=1, rank=5) == low
    # A rank of at least the frames keeps every capture exactly.
    assert cli_json(cli, tmp_path, paths, *opts, "--input-rank", 30) == cli_json(cli, tmp_path, paths, *opts)


def test_permuted_columns_two_captures_and_common_markers(tmp_path, cli):
    """Captures whose columns come in another order pool by name (the CLI's JSON byte for byte);
    two captures are held out one against the other; --common-markers pools on the shared
    markers, and without it the missing marker is named with its capture."""
    paths = write_captures(tmp_path, 30, 24, [1, 2, 3])
    pos, names, rate = optimark.read_capture(paths[1])
    order = list(range(len(names)))[::-1]
    permuted = str(tmp_path / "permuted.csv")
    optimark.write_capture(permuted, np.ascontiguousarray(pos[:, order, :]), [names[j] for j in order], rate)
    options = dict(methods=["qr", "optimized"], counts=[4], stride=1)
    plain = archive.evaluate_json([paths[0], paths[1], paths[2]], **options)
    mixed = archive.evaluate_json([paths[0], permuted, paths[2]], **options)
    assert mixed.replace(permuted, paths[1]).replace("permuted.csv", "actor2.csv") == plain
    assert mixed == cli_json(cli, tmp_path, [paths[0], permuted, paths[2]], "--stride", 1, "--methods",
                             "qr,optimized", "--counts", 4)
    two = json.loads(archive.evaluate_json(paths[:2], **options))
    assert two["protocol"]["inputs"] == 2
    assert "the other capture alone" in two["protocol"]["inner_folds"]
    assert all(len(r["rmse_mm_nested_per_input"]) == 2 for r in two["results"])
    # One marker fewer in the third capture.
    fewer = str(tmp_path / "fewer.csv")
    pos3, names3, _ = optimark.read_capture(paths[2])
    optimark.write_capture(fewer, np.ascontiguousarray(pos3[:, 1:, :]), names3[1:], rate)
    with pytest.raises(ValueError, match=r"archive\.markers.*'" + names3[0] + "' is missing from '.*fewer.csv'"):
        archive.evaluate_json([paths[0], paths[1], fewer], **options)
    common = json.loads(archive.evaluate_json([paths[0], paths[1], fewer], common_markers=True, **options))
    assert common["protocol"]["markers_evaluated"] == 29
    assert common["inputs"][0]["markers_dropped"] == [names3[0]]
    assert "markers_dropped" not in common["inputs"][2]
    lay = archive.layout([paths[0], paths[1], fewer], 4, method="qr", stride=1, common_markers=True)
    assert len(lay.selected_) == 4 and names3[0] not in lay.selected_
