"""The driving rig's targets (issue 32), measured; not a test.

    PYTHONPATH=build/python python3 benchmarks/python/rig_targets.py --cli build/apps/optimark [--work DIR]
        [--vertices 35709] [--frames 67] [--markers 40] [--skip-scale] [--skip-accuracy]

1. Accuracy: the three models' held-out vertex RMSE and edge RMSE (the rigs' own block
   cross-validation, rig/fit_rig.hpp) on the built-in capture and a synthetic 468-marker dense
   capture (optimark.synthesize_dense), at K = 10, 20, 40 variance-free seed layouts
   (optimark.layout with target_count), and on AnimFace (fit on three takes, drive the fourth:
   the vertex RMSE of the fourth take's markers driven from its layout markers), when
   ../shared/data is there; and the issue's protocol through `optimark evaluate --driving-models`:
   the synthetic face plain and nested, AnimFace leave-one-take-out (--folds by-input, nested),
   variance and seed layouts.
2. Scale: at V vertices x T frames (default 35,709 x 67), K markers, P = 8: `optimark rig`'s
   wall time and peak RSS (/usr/bin/time), the rig file's size, and driving 1,000 frames
   (`optimark drive --rig` to a take, and Rig.drive in Python: the vertices' positions).
Prints one line per measurement.
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

import optimark

SOURCE = pathlib.Path(__file__).resolve().parents[2]


def timed(cmd):
    """Runs `cmd` under /usr/bin/time: (seconds, peak RSS in MB, stdout)."""
    r = subprocess.run(["/usr/bin/time", "-f", "TIME %e %M"] + [str(c) for c in cmd], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(map(str, cmd))}\n{r.stderr}")
    line = [l for l in r.stderr.splitlines() if l.startswith("TIME ")][-1].split()
    return float(line[1]), float(line[2]) / 1024, r.stdout


def accuracy(pos, names, label, counts, regions=None):
    for k in counts:
        lay = optimark.layout(pos, names, regions=regions, target_count=k)
        row = {}
        for model in ("influence", "linear", "sparse"):
            rig = optimark.fit_rig(pos, names, layout=lay, model=model, max_markers=8)
            row[model] = (rig.rmse_mm, rig.edge_rmse_mm)
        s, l, i = row["sparse"], row["linear"], row["influence"]
        print(f"{label} K={len(lay.markers)}: vertex RMSE influence {i[0]:.3f} linear {l[0]:.3f} sparse {s[0]:.3f} mm "
              f"(sparse/linear {s[0] / l[0]:.2f}, sparse/influence {s[0] / i[0]:.2f}); edge RMSE influence {i[1]:.3f} "
              f"linear {l[1]:.3f} sparse {s[1]:.3f} mm (sparse/linear {s[1] / l[1]:.2f})", flush=True)


def animface(counts):
    folder = pathlib.Path(os.environ.get("OPTIMARK_SHARED_DIR", SOURCE.parent / "shared")) / "data" / "animface-mocap"
    takes = ["CheeksMoCap.ma", "EyebrowsMoCap.ma", "JawMoCap.ma", "NoseMoCap.ma"]
    if not all((folder / t).exists() for t in takes):
        print(f"animface: SKIPPED ({folder} absent)")
        return
    data = [optimark.read_capture(str(folder / t)) for t in takes]
    names = data[0][1]
    for k in counts:
        per = {m: [] for m in ("influence", "linear", "sparse")}
        for held in range(4):
            train = [d[0][:, [d[1].index(n) for n in names], :] for i, d in enumerate(data) if i != held]
            # Each take displaced from its own first frame, then stacked (one rest pose).
            pos = np.concatenate([t - t[:1] + train[0][:1] for t in train], axis=0)
            pos = np.ascontiguousarray(pos)
            lay = optimark.layout(pos, names, target_count=k)
            test = np.ascontiguousarray(data[held][0][:, [data[held][1].index(n) for n in names], :])
            idx = [names.index(m) for m in lay.markers]
            for model in per:
                rig = optimark.fit_rig(pos, names, layout=lay, model=model, max_markers=8)
                driven = rig.drive(np.ascontiguousarray(test[:, idx, :]), names=lay.markers)
                truth = test - test[:1] + rig.rest[None, :, :]
                ok = np.isfinite(truth).all(axis=(1, 2)) & np.isfinite(driven).all(axis=(1, 2))
                err = np.linalg.norm(driven[ok] - truth[ok], axis=2)
                per[model].append(float(np.sqrt(np.mean(err ** 2))))
        m = {k2: float(np.mean(v)) for k2, v in per.items()}
        print(f"animface leave-one-take-out K={k}: vertex RMSE influence {m['influence']:.3f} linear {m['linear']:.3f} "
              f"sparse {m['sparse']:.3f} mm (sparse/linear {m['sparse'] / m['linear']:.2f}, sparse/influence "
              f"{m['sparse'] / m['influence']:.2f})", flush=True)


def protocol(cli, work, label, args):
    """`optimark evaluate ARGS --driving-models`: per method and K, the three rigs' held-out
    vertex and edge RMSE, plain (the layout chosen on all frames) and nested (each block's
    layout chosen without it: models_nested), with the issue's ratios."""
    out = work / (label.replace(" ", "_") + ".json")
    t, rss, _ = timed([cli, "evaluate", "-q", *args, "--driving-models", "--json", out])
    for row in json.loads(out.read_text())["driving_models"]:
        for key in ("models", "models_nested"):
            if key not in row:
                continue
            m = {r["model"]: r for r in row[key]}
            s, l, i = m["sparse"], m["linear"], m["influence"]
            print(f"{label} {'nested' if key == 'models_nested' else 'plain'} {row['method']} K={row['count']}: vertex "
                  f"RMSE influence {i['rmse_mm']:.3f} linear {l['rmse_mm']:.3f} sparse {s['rmse_mm']:.3f} mm "
                  f"(sparse/linear {s['rmse_mm'] / l['rmse_mm']:.2f}, sparse/influence "
                  f"{s['rmse_mm'] / i['rmse_mm']:.2f}, influence/linear {i['rmse_mm'] / l['rmse_mm']:.2f}); edge "
                  f"sparse/linear {s['edge_rmse_mm'] / l['edge_rmse_mm']:.2f}", flush=True)
    print(f"{label}: {t:.1f} s, {rss:.0f} MB", flush=True)


def scale(cli, work, vertices, frames, markers):
    pos, names, rate = optimark.synthesize_dense(vertices, frames)
    dense = work / "dense.c3d"
    optimark.write_capture(str(dense), pos, names, rate)
    layout = work / "layout.json"
    t, rss, _ = timed([cli, "layout", "-q", "--input", dense, "--target-count", markers, "--json", layout])
    print(f"scale {vertices} x {frames}: layout --target-count {markers}: {t:.1f} s, {rss:.0f} MB", flush=True)
    rig = work / "rig.glb"
    t, rss, out = timed([cli, "rig", "-q", "--input", dense, "--layout", layout, "--model", "sparse", "--max-markers", 8,
                         "--out", rig])
    print(f"scale {vertices} x {frames}: rig --model sparse --max-markers 8: {t:.1f} s, {rss:.0f} MB, file "
          f"{rig.stat().st_size / 1e6:.1f} MB; {out.strip()}", flush=True)
    lay = json.loads(layout.read_text())
    k = [m["name"] for m in lay["layout"]]
    idx = [names.index(n) for n in k]
    # 1,000 frames of the layout markers: the capture's frames, back and forth.
    order = np.concatenate([np.arange(frames), np.arange(frames - 2, 0, -1)])
    order = np.resize(order, 1000)
    perf = np.ascontiguousarray(pos[order][:, idx, :])
    perf_file = work / "performance.c3d"
    optimark.write_capture(str(perf_file), perf, k, rate)
    take = work / "take.glb"
    t, rss, _ = timed([cli, "drive", "-q", "--rig", rig, "--input", perf_file, "--out", take])
    print(f"scale: drive --rig, 1000 frames to a take: {t:.2f} s, {rss:.0f} MB, take {take.stat().st_size / 1e6:.1f} MB",
          flush=True)
    fitted = optimark.fit_rig(pos, names, layout=k, model="sparse", max_markers=8)  # every marker a vertex
    start = time.perf_counter()
    driven = fitted.drive(perf, names=k)
    print(f"scale: Rig.drive, 1000 frames of {driven.shape[1]} vertices' positions: {time.perf_counter() - start:.2f} s",
          flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default=str(SOURCE / "build" / "apps" / "optimark"))
    ap.add_argument("--work", default=None)
    ap.add_argument("--vertices", type=int, default=35709)
    ap.add_argument("--frames", type=int, default=67)
    ap.add_argument("--markers", type=int, default=40)
    ap.add_argument("--skip-scale", action="store_true")
    ap.add_argument("--skip-accuracy", action="store_true")
    a = ap.parse_args()
    work = pathlib.Path(a.work or tempfile.mkdtemp(prefix="optimark_rig_"))
    work.mkdir(parents=True, exist_ok=True)
    if not a.skip_accuracy:
        pos, names, rate = optimark.builtin_capture()
        accuracy(np.ascontiguousarray(pos[::5]), names, "built-in (every 5th frame)", [10, 20, 40],
                 regions=optimark.builtin_regions())
        pos, names, rate = optimark.synthesize_dense(468, 232)
        accuracy(pos, names, "synthetic 468 x 232", [10, 20, 40])
        animface([10, 15, 20])
        # The issue's own protocol, through evaluate --driving-models: the synthetic face plain
        # and nested, and AnimFace leave-one-take-out (nested), for variance and seed layouts.
        synth = work / "synthetic_468x232.c3d"
        optimark.write_capture(str(synth), *optimark.synthesize_dense(468, 232))
        protocol(a.cli, work, "synthetic 468 x 232 evaluate", ["--input", synth, "--stride", "1", "--nested",
                                                               "--methods", "variance,seed", "--counts", "10,20,40"])
        folder = pathlib.Path(os.environ.get("OPTIMARK_SHARED_DIR", SOURCE.parent / "shared")) / "data" / "animface-mocap"
        takes = [folder / t for t in ("CheeksMoCap.ma", "EyebrowsMoCap.ma", "JawMoCap.ma", "NoseMoCap.ma")]
        if all(t.exists() for t in takes):
            protocol(a.cli, work, "animface by-input", ["--inputs", ",".join(map(str, takes)), "--folds", "by-input",
                                                        "--stabilize", "auto", "--methods", "variance,seed",
                                                        "--counts", "10,15,20"])
    if not a.skip_scale:
        scale(a.cli, work, a.vertices, a.frames, a.markers)


if __name__ == "__main__":
    main()
