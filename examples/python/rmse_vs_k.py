#!/usr/bin/env python3
"""Lay out a real take and plot held-out RMSE against the marker count K.

    PYTHONPATH=build/python python3 examples/python/rmse_vs_k.py [--take FILE] [--counts 6,10,15,20]

The take defaults to AnimFace's JawMoCap.ma (../shared/data; AnimFace, CC BY-SA 4.0), else the
built-in synthetic capture. For each K it chooses K markers with optimark's recommendation
(method "optimized") and with QR pivoting, scores them (cross-validated RMSE, mm: the number
`optimark evaluate` reports) and writes rmse_vs_k.csv; with matplotlib installed, also
rmse_vs_k.png (without it the plot is skipped, the numbers are not).
"""
import argparse
import os
import pathlib
import sys

import optimark

here = pathlib.Path(__file__).resolve()
default_take = here.parents[2].parent / "shared" / "data" / "animface-mocap" / "JawMoCap.ma"

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--take", default=str(default_take))
ap.add_argument("--counts", default="6,10,15,20")
ap.add_argument("--out", default="rmse_vs_k", help="output prefix (.csv, .png)")
args = ap.parse_args()
counts = [int(k) for k in args.counts.split(",")]

if os.path.exists(args.take):
    positions, names, rate = optimark.read_capture(args.take)
    label = os.path.basename(args.take) + (" (AnimFace, CC BY-SA 4.0)" if "animface" in args.take else "")
else:
    positions, names, rate = optimark.builtin_capture()
    label = "built-in synthetic capture"
print(f"{label}: {positions.shape[0]} frames, {positions.shape[1]} markers, {rate:g} Hz")

layout = optimark.layout(positions, names, target_count=counts[-1])
print(f"seed layout for K = {counts[-1]}: {len(layout.markers)} markers: {', '.join(layout.markers)}")

rows = []
for method in ["optimized", "qr"]:
    for k in counts:
        sel = optimark.MarkerSelector(n_markers=k, method=method).fit(positions, names)
        rows.append((method, k, sel.score(positions, names)))
        print(f"{method:>9} K = {k:3d}: RMSE {rows[-1][2]:.3f} mm")

pathlib.Path(args.out).parent.mkdir(parents=True, exist_ok=True)
with open(args.out + ".csv", "w") as f:
    f.write("method,K,rmse_mm\n")
    for method, k, e in rows:
        f.write(f"{method},{k},{e:.6f}\n")
print(f"wrote {args.out}.csv")

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib not installed: the plot is skipped (Debian: python3-matplotlib)")
    sys.exit(0)
fig, ax = plt.subplots(figsize=(6, 4))
for method in ["optimized", "qr"]:
    ax.plot([k for m, k, _ in rows if m == method], [e for m, _, e in rows if m == method], "o-", label=method)
ax.set_xlabel("markers K")
ax.set_ylabel("cross-validated RMSE (mm)")
ax.set_title(label, fontsize=9)
ax.legend()
fig.tight_layout()
fig.savefig(args.out + ".png", dpi=120)
print(f"wrote {args.out}.png")
