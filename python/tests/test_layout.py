"""optimark.layout: the CLI's report byte for byte, the clusters, the GIL released."""
import json
import threading
import time

import numpy as np
import pytest

import optimark


def test_builtin_layout_json_is_the_cli_s(tmp_path, cli):
    out = tmp_path / "builtin.json"
    cli("layout", "--quiet", "--json", out)
    pos, names, rate = optimark.builtin_capture()
    result = optimark.layout(pos, names)
    assert result.to_json() == out.read_text()
    # The built-in capture carries its six regions.
    assert list(result.clusters) == list(optimark.builtin_regions())


def test_animface_layout_json_is_the_cli_s(tmp_path, cli, animface):
    take = animface("JawMoCap.ma")
    out = tmp_path / "jaw.json"
    cli("layout", "--quiet", "--input", take, "--target-count", 12, "--json", out)
    pos, names, rate = optimark.read_capture(str(take))
    result = optimark.layout(pos, names, target_count=12)
    assert result.to_json() == out.read_text()
    assert len(result.markers) == 12


def test_stabilized_layout_json_is_the_cli_s(tmp_path, cli):
    out = tmp_path / "stab.json"
    cli("layout", "--quiet", "--stabilize", "auto", "--refinement", "1.2", "--json", out)
    pos, names, _ = optimark.builtin_capture()
    result = optimark.layout(pos, names, stabilize="auto", refinement=1.2)
    assert result.to_json() == out.read_text()


def test_copied_array_gives_the_same_layout():
    pos, names, rate = optimark.builtin_capture()
    view = optimark.layout(pos, names)  # in place: the capture's regions, rate and source
    regions = optimark.builtin_regions()
    for copied in [np.ascontiguousarray(pos), np.asfortranarray(pos), np.array(pos)]:
        got = optimark.layout(copied, names, regions=regions, rate=rate, source="built-in")
        assert got.to_json() == view.to_json()


def test_clusters_partition_each_region():
    pos, names, _ = optimark.builtin_capture()
    result = optimark.layout(pos, names, target_count=30)
    regions = optimark.builtin_regions()
    reps = []
    for region, clusters in result.clusters.items():
        members = [m for _, ms in clusters for m in ms]
        assert sorted(members) == sorted(regions[region])  # every marker once
        for rep, ms in clusters:
            assert rep in ms
            reps.append(rep)
    assert reps == result.markers
    report = json.loads(result.to_json())
    assert [m["name"] for m in report["layout"]] == result.markers


def test_float32_positions_accepted():
    pos, names, _ = optimark.builtin_capture()
    result = optimark.layout(pos.astype(np.float32), names)
    assert len(result.markers) > 0


def test_gil_is_released():
    """Two threads run a layout at once, each getting the single-thread answer, while this
    thread keeps running: it counts its ticks while both workers are inside the call. Were
    the GIL held there, no Python would run in any other thread while a worker is inside, and
    the count would stay near 0 (a tick can fall between a flag being set and the call)."""
    pos, names, _ = optimark.builtin_capture()
    # Longer, so that the work dominates, and the library's own memory (no copy on the way in).
    cap = optimark.Capture(4 * pos.shape[0], pos.shape[1], names)
    cap.positions[:] = np.concatenate([pos] * 4, axis=0)
    big = cap.positions
    expected = optimark.layout(big, names, stride=1, threads=1).to_json()
    results, errors = [None, None], []
    inside = [False, False]

    def work(i):
        try:
            inside[i] = True
            results[i] = optimark.layout(big, names, stride=1, threads=1).to_json()
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)
        finally:
            inside[i] = False

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    both_inside = 0
    while any(t.is_alive() for t in threads):
        if all(inside):
            both_inside += 1
        time.sleep(0.001)
    for t in threads:
        t.join()
    print(f"two layouts at once: {time.perf_counter() - t0:.2f} s, {both_inside} ticks with both inside")
    assert not errors and results == [expected, expected]
    assert both_inside > 20, "this thread did not run while both layouts ran: the GIL was held"


def test_to_html_is_the_cli_s(tmp_path, cli):
    """Layout.to_html() writes the viewer page of `optimark layout --html`, byte for byte."""
    out = tmp_path / "builtin.html"
    cli("layout", "--quiet", "--html", out)
    pos, names, rate = optimark.builtin_capture()
    page = optimark.layout(pos, names).to_html(credit="built-in synthetic dense capture (optimark synth, seed 1)")
    assert page == out.read_text()
    assert page.startswith("<!DOCTYPE html>")
    assert "optimark-positions" in page
