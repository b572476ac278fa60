#!/usr/bin/env python3
"""The viewer page's size and load time, in headless Chromium (SwiftShader WebGL, no GPU).

For each capture: the page `optimark layout --html` writes (bytes), and the time from asking
the browser to open the file to the page's first frame drawn (window.optimarkViewer.ready,
set after the first render), the median of --repeats loads. Captures:
  builtin    the built-in capture, the seed method (target: <= 2 MB)
  dense      optimark.synthesize_dense(35709, 67, 3), `--method qr --target-count 40
             --stride 1` (targets: <= 40 MB, <= 5 s)
  face4d     `optimark synth --kind face4d --markers 35709 --frames 67 --seed 3`, the same
             layout (a face-like capture: the same size of page, other clusters)
Usage (from the repository root, after scripts/setup):
  PYTHONPATH=build/python python3 benchmarks/viewer/viewer_load.py [--smoke] [--repeats 3]
--smoke: a 2,000-marker x 20-frame capture instead of the dense one and one load: the tests
run it (its timings are not tests). Prints a Markdown table; exits 0 with "SKIPPED: ..."
where Chromium, its driver or Selenium is missing.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("OPTIMARK_CLI", os.path.join(ROOT, "build", "apps", "optimark"))


def browser():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.options import Options
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        return None, "python3-selenium is not installed"
    chromium = shutil.which("chromium")
    driver = shutil.which("chromedriver") or "/usr/bin/chromedriver"
    if not chromium or not os.path.exists(driver):
        return None, "chromium and chromium-driver are not installed"
    o = Options()
    o.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--use-angle=swiftshader",
              "--enable-unsafe-swiftshader", "--window-size=1280,800", "--no-first-run"):
        o.add_argument(a)
    return webdriver.Chrome(service=Service(driver), options=o), None


def load_seconds(d, path):
    t0 = time.perf_counter()
    d.get("file://" + os.path.abspath(path))
    while not d.execute_script("return !!(window.optimarkViewer && window.optimarkViewer.ready)"):
        if time.perf_counter() - t0 > 120:
            raise RuntimeError(path + ": not ready after 120 s")
        time.sleep(0.01)
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--smoke", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    d, why = browser()
    if d is None:
        print("SKIPPED: " + why)
        return 0
    import optimark
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        pages = []
        builtin = os.path.join(tmp, "builtin.html")
        subprocess.run([CLI, "layout", "-q", "--html", builtin], check=True, stdout=subprocess.DEVNULL)
        pages.append(("built-in capture, seed method", builtin))
        m, n = (2000, 20) if a.smoke else (35709, 67)
        csv = os.path.join(tmp, "dense.csv")
        optimark.write_capture(csv, *optimark.synthesize_dense(m, n, 3)[:2])
        dense = os.path.join(tmp, "dense.html")
        subprocess.run([CLI, "layout", "-q", "--input", csv, "--stride", "1", "--method", "qr", "--target-count",
                        "40", "--html", dense], check=True, stdout=subprocess.DEVNULL)
        pages.append((f"synthesize_dense({m}, {n}, 3), qr, K = 40", dense))
        # A face-like capture (synthesize_4d_face: a real 4D face's statistics), written by the tool.
        face4d_csv = os.path.join(tmp, "face4d.csv")
        subprocess.run([CLI, "synth", "-q", "--kind", "face4d", "--markers", str(m), "--frames", str(n), "--seed", "3",
                        "--out", face4d_csv], check=True, stdout=subprocess.DEVNULL)
        face4d = os.path.join(tmp, "face4d.html")
        subprocess.run([CLI, "layout", "-q", "--input", face4d_csv, "--stride", "1", "--method", "qr", "--target-count",
                        "40", "--html", face4d], check=True, stdout=subprocess.DEVNULL)
        pages.append((f"synthesize_4d_face({m}, {n}, 3), qr, K = 40", face4d))
        repeats = 1 if a.smoke else a.repeats
        for label, path in pages:
            times = [load_seconds(d, path) for _ in range(repeats)]
            rows.append((label, os.path.getsize(path), statistics.median(times), repeats))
    d.quit()
    print("| page | size (MB) | open to first frame (s, median) | loads |")
    print("| --- | ---: | ---: | ---: |")
    for label, size, t, r in rows:
        print(f"| {label} | {size / 1e6:.2f} | {t:.2f} | {r} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
