#!/usr/bin/env python3
"""Blender as a real client of optimark's rig (ctest blender.rig): the tool writes a rig of the
built-in capture and a take of it (and the same take as OBJ frames), and Blender's own glTF
importer, headless, reads them (check_rig.py); then the add-on blender/optimark_layout.py puts
the layout on the take's face and Cycles renders it to OUT_DIR/blender_layout.png
(check_layout.py; the README's screenshot). Prints "SKIPPED: ..." and exits 0 where Debian's
blender is not installed. Usage: blender_rig.py OPTIMARK_CLI OUT_DIR"""
import json
import os
import shutil
import subprocess
import sys

cli, out = sys.argv[1], sys.argv[2]
blender_exe = shutil.which("blender")
if not blender_exe:
    print("SKIPPED: Debian's blender is not installed (apt-get install blender)")
    sys.exit(0)


def run(*args):
    """optimark ARGS; exits naming the command when it fails; returns its result."""
    r = subprocess.run([cli, *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"optimark {' '.join(args)} failed: {r.stdout}{r.stderr}")
    return r


def fresh_dir(name):
    """OUT/name, emptied: OBJ frames of an earlier run would be compared too."""
    os.makedirs(p(name), exist_ok=True)
    for f in os.listdir(p(name)):
        os.remove(os.path.join(p(name), f))


p = lambda name: os.path.join(out, name)  # noqa: E731
fresh_dir("frames")
run("synth", "-q", "--out", p("dense.csv"), "--regions-out", p("regions.json"))
run("layout", "-q", "--input", p("dense.csv"), "--regions", p("regions.json"), "--stride", "5", "--target-count", "10",
    "--json", p("layout.json"))
run("rig", "-q", "--input", p("dense.csv"), "--layout", p("layout.json"), "--model", "sparse", "--stride", "5",
    "--out", p("rig.glb"))
run("drive", "-q", "--rig", p("rig.glb"), "--input", p("dense.csv"), "--max-frames", "12", "--out", p("take.glb"))
run("drive", "-q", "--rig", p("rig.glb"), "--input", p("dense.csv"), "--max-frames", "12", "--out",
    p("frames/take.obj"))
# A face whose markers move more than Blender's shape keys reach in mm (-10..10): the built-in
# capture's first 600 frames with their motion from frame 0 made 15 times larger (up to about
# 20 mm). In mm, drive says it would clamp; a rig in cm (--weight-unit cm) plays it exactly.
with open(p("dense.csv")) as f, open(p("wide.csv"), "w") as g:
    head = f.readline()
    g.write(head)
    first = None
    for i, line in enumerate(f):
        if i == 600:
            break
        cells = line.rstrip("\n").split(",")
        values = [float(v) for v in cells[2:]]
        first = first or values
        g.write(",".join(cells[:2] + [repr(a + 15 * (v - a)) for a, v in zip(first, values)]) + "\n")
run("layout", "-q", "--input", p("wide.csv"), "--regions", p("regions.json"), "--target-count", "10",
    "--json", p("wide_layout.json"))
with open(p("wide_layout.json")) as f:
    wide_k = len(json.load(f)["layout"])
run("rig", "-q", "--input", p("wide.csv"), "--layout", p("wide_layout.json"), "--model", "sparse", "--out",
    p("wide_mm.glb"))
r = run("drive", "-q", "--rig", p("wide_mm.glb"), "--input", p("wide.csv"), "--max-frames", "12", "--out",
        p("wide_mm_take.glb"))
assert "Blender's shape keys stop at -10..10" in r.stderr, r.stderr
print("wide face in mm:", r.stderr.strip())
run("rig", "-q", "--input", p("wide.csv"), "--layout", p("wide_layout.json"), "--model", "sparse", "--weight-unit", "cm",
    "--out", p("wide_cm.glb"))
fresh_dir("wide_frames")
for target in ("wide_cm_take.glb", "wide_frames/take.obj"):
    r = run("drive", "-q", "--rig", p("wide_cm.glb"), "--input", p("wide.csv"), "--max-frames", "12", "--out", p(target))
    assert "stop at -10..10" not in r.stderr, r.stdout + r.stderr

here = os.path.dirname(os.path.abspath(__file__))
addons = os.path.join(os.path.dirname(os.path.dirname(here)), "blender")


def blender(script, *args):
    """Blender, headless, running tests/blender/SCRIPT -- ARGS; its result."""
    return subprocess.run([blender_exe, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                           os.path.join(here, script), "--", *args], capture_output=True, text=True, timeout=600)


def blender_check(script, *args, ok):
    r = blender(script, *args)
    print(r.stdout[-4000:])
    if r.returncode != 0 or ok not in r.stdout:
        print(r.stderr[-4000:])
        sys.exit(1)


blender_check("check_rig.py", p("rig.glb"), p("take.glb"), p("frames"), "10", ok="BLENDER_RIG_OK")
# The same face in mm does clamp in Blender (so the note is no false alarm): check_rig.py fails.
fresh_dir("wide_mm_frames")
run("drive", "-q", "--rig", p("wide_mm.glb"), "--input", p("wide.csv"), "--max-frames", "12", "--out",
    p("wide_mm_frames/take.obj"))
r = blender("check_rig.py", p("wide_mm.glb"), p("wide_mm_take.glb"), p("wide_mm_frames"), str(wide_k))
clamped = [line for line in r.stdout.splitlines() if "largest difference" in line]
assert r.returncode != 0 and "BLENDER_RIG_OK" not in r.stdout and clamped, r.stdout[-2000:] + r.stderr[-2000:]
print("wide face in mm, in Blender (clamped, as expected):", clamped[0])
blender_check("check_rig.py", p("wide_cm.glb"), p("wide_cm_take.glb"), p("wide_frames"), str(wide_k), ok="BLENDER_RIG_OK")
blender_check("check_layout.py", addons, p("take.glb"), p("layout.json"), "10", p("blender_layout.png"),
              ok="BLENDER_LAYOUT_OK")
