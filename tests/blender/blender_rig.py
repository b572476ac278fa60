#!/usr/bin/env python3
"""Blender as a real client of optimark's rig (ctest blender.rig): the tool writes a rig of the
built-in capture and a take of it (and the same take as OBJ frames), and Blender's own glTF
importer, headless, reads them (check_rig.py); then the add-on blender/optimark_layout.py puts
the layout on the take's face and Cycles renders it to OUT_DIR/blender_layout.png
(check_layout.py; the README's screenshot). Prints "SKIPPED: ..." and exits 0 where Debian's
blender is not installed. Usage: blender_rig.py OPTIMARK_CLI OUT_DIR"""
import os
import shutil
import subprocess
import sys

cli, out = sys.argv[1], sys.argv[2]
blender = shutil.which("blender")
if not blender:
    print("SKIPPED: Debian's blender is not installed (apt-get install blender)")
    sys.exit(0)
os.makedirs(os.path.join(out, "frames"), exist_ok=True)
for f in os.listdir(os.path.join(out, "frames")):
    os.remove(os.path.join(out, "frames", f))


def run(*args):
    r = subprocess.run([cli, *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"optimark {' '.join(args)} failed: {r.stdout}{r.stderr}")


p = lambda name: os.path.join(out, name)  # noqa: E731
run("synth", "-q", "--out", p("dense.csv"), "--regions-out", p("regions.json"))
run("layout", "-q", "--input", p("dense.csv"), "--regions", p("regions.json"), "--stride", "5", "--target-count", "10",
    "--json", p("layout.json"))
run("rig", "-q", "--input", p("dense.csv"), "--layout", p("layout.json"), "--model", "sparse", "--stride", "5",
    "--out", p("rig.glb"))
run("drive", "-q", "--rig", p("rig.glb"), "--input", p("dense.csv"), "--max-frames", "12", "--out", p("take.glb"))
run("drive", "-q", "--rig", p("rig.glb"), "--input", p("dense.csv"), "--max-frames", "12", "--out",
    p("frames/take.obj"))
here = os.path.dirname(os.path.abspath(__file__))
addons = os.path.join(os.path.dirname(os.path.dirname(here)), "blender")


def blender_check(script, *args, ok):
    r = subprocess.run([blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                        os.path.join(here, script), "--", *args], capture_output=True, text=True, timeout=600)
    print(r.stdout[-4000:])
    if r.returncode != 0 or ok not in r.stdout:
        print(r.stderr[-4000:])
        sys.exit(1)


blender_check("check_rig.py", p("rig.glb"), p("take.glb"), p("frames"), "10", ok="BLENDER_RIG_OK")
blender_check("check_layout.py", addons, p("take.glb"), p("layout.json"), "10", p("blender_layout.png"),
              ok="BLENDER_LAYOUT_OK")
