#!/usr/bin/env python3
"""The Python call of optimark.correlation against numpy.corrcoef, at equal threads, with
numpy's OpenBLAS at its best core.

    PYTHONPATH=build/python python3 benchmarks/python/correlation.py [--markers 141] [--frames 6000]

Prints the median (and best) of N wall times per call (double; the two optimark calls timed
round robin, one of each a round, so that their ratio is back to back) of
  optimark.correlation(F-ordered (T, M, 3) array, metric="per-axis")  (read in place)
  optimark.correlation(C-ordered array, numpy's default)               (read in place, picked out of each row as packed)
  numpy.corrcoef per axis                                              (Debian's numpy, OpenBLAS)
twice: every call on one thread (optimark threads=1, numpy's OpenBLAS with
OPENBLAS_NUM_THREADS=1), then every call on its default threads (optimark: all cores; numpy's
OpenBLAS: its own default). numpy's OpenBLAS reads OPENBLAS_CORETYPE, OPENBLAS_L2_SIZE and
OPENBLAS_NUM_THREADS when it is loaded, and a machine may set an older core than its CPU runs
(this one sets Haswell on an AVX-512 CPU), so each setting runs in a child process of this
script with the best core type the CPU supports (SkylakeX with AVX-512, Haswell with AVX2 + FMA)
and OPENBLAS_L2_SIZE unset; the core that ran (openblas_get_corename, read through ctypes from
the library numpy loaded) is printed beside each row, as is the one the environment set, timed
once more at one thread for comparison. Compare the first row with bench_correlation's
BM_CorrelationOptimized<double>/markers:M/frames:T (the same kernel, from C++), on the same machine:
  build/benchmarks/bench_correlation --benchmark_filter='BM_CorrelationOptimized<double>/markers:141/frames:6000'
--smoke runs one tiny call of each (the test suite's check that the script works).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time


def best_core():
    """The best OpenBLAS core type this CPU runs, from /proc/cpuinfo's flags (None if unknown)."""
    try:
        flags = set(re.search(r"^flags\s*:(.*)$", open("/proc/cpuinfo").read(), re.M).group(1).split())
    except (OSError, AttributeError):
        return None
    if {"avx512f", "avx512dq", "avx512bw", "avx512vl"} <= flags:
        return "SkylakeX"
    if {"avx2", "fma"} <= flags:
        return "Haswell"
    return None


def openblas_core():
    """The core of the OpenBLAS that numpy loaded (None when numpy's BLAS is not OpenBLAS)."""
    import ctypes
    maps = open("/proc/self/maps").read()
    for lib in sorted(set(re.findall(r"(/\S*openblas\S*\.so\S*)", maps))):
        try:
            f = ctypes.CDLL(lib).openblas_get_corename
            f.restype = ctypes.c_char_p
            return f().decode()
        except (OSError, AttributeError):
            continue
    return None


def measure(a, threads):
    """The three timings in this process (its OpenBLAS as loaded); threads: 1 or None (defaults)."""
    import numpy as np
    import optimark
    rng = np.random.default_rng(0x5eed)
    t = np.arange(a.frames)[:, None, None]
    pos = 1000 * rng.random((1, a.markers, 3)) + 10 * rng.random((1, a.markers, 3)) * np.sin(
        0.01 * t + 6.283 * rng.random((1, a.markers, 3))) + rng.random((a.frames, a.markers, 3))
    c_order = np.ascontiguousarray(pos)
    f_order = np.asfortranarray(pos)
    kw = {"threads": 1} if threads == 1 else {}

    def timed(named):
        """Median and best wall time of each call, the calls timed round robin (one of each a
        round), so that a change in the host's load between rounds moves them alike."""
        times = {k: [] for k in named}
        for f in named.values():
            f()  # warm: the kernel's workspace, numpy's caches
        for _ in range(a.repeats):
            for k, f in named.items():
                t0 = time.perf_counter()
                f()
                times[k].append(time.perf_counter() - t0)
        return {k: [sorted(ts)[len(ts) // 2], min(ts)] for k, ts in times.items()}

    # numpy is timed in a loop of its own: its OpenBLAS threads spin for a while after each call,
    # and on the default threads they then took the cores from the next optimark call (75 ms
    # against 3 ms measured round robin on the 2-core VM).
    out = {"core": openblas_core(), "kernel": optimark.kernel_description()}
    out.update(timed({"in_place": lambda: optimark.correlation(f_order, metric="per-axis", **kw),
                      "c_order": lambda: optimark.correlation(c_order, metric="per-axis", **kw)}))
    out.update(timed({"numpy": lambda: [np.corrcoef(c_order[:, :, k], rowvar=False) for k in range(3)]}))
    return out


def child(a, threads, core):
    """measure() in a child process whose OpenBLAS loads `core` (None: the environment's)."""
    env = dict(os.environ)
    if core:
        env["OPENBLAS_CORETYPE"] = core
        env.pop("OPENBLAS_L2_SIZE", None)
    if threads == 1:
        env["OPENBLAS_NUM_THREADS"] = "1"
    else:
        env.pop("OPENBLAS_NUM_THREADS", None)
    args = [sys.executable, __file__, "--child", str(threads or 0), "--markers", str(a.markers),
            "--frames", str(a.frames), "--repeats", str(a.repeats)]
    out = subprocess.run(args, env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--markers", type=int, default=141)
    ap.add_argument("--frames", type=int, default=6000)
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--smoke", action="store_true")
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.smoke:
        a.markers, a.frames, a.repeats = 8, 64, 1
    if a.child is not None:
        print(json.dumps(measure(a, a.child or None)))
        return
    best = best_core()
    env_core = os.environ.get("OPENBLAS_CORETYPE")

    def show(label, t, ref=None):
        extra = f"   ({t[0] / ref[0]:.2f}x optimark in place)" if ref else ""
        print(f"  {label:44s} median {t[0] * 1e3:8.3f} ms   best {t[1] * 1e3:8.3f} ms{extra}")

    print(f"{a.markers} markers x {a.frames} frames, double, {a.repeats} calls; numpy's OpenBLAS at the best "
          f"core this CPU runs ({best or 'unknown: as loaded'}; the environment set "
          f"{env_core or 'none'}):")
    for threads, title in ((1, "one thread each"), (None, f"default threads each (optimark: {os.cpu_count()})")):
        r = child(a, threads, best)
        print(f" {title} ({r['kernel']}; numpy's OpenBLAS core {r['core']}):")
        show("optimark.correlation, in place", r["in_place"])
        show("optimark.correlation, C order", r["c_order"], r["in_place"])
        show(f"numpy.corrcoef x 3 ({r['core']})", r["numpy"], r["in_place"])
    if env_core and env_core != best:
        r = child(a, 1, None)
        print(f" one thread, numpy's OpenBLAS as the environment set it (core {r['core']}):")
        show(f"numpy.corrcoef x 3 ({r['core']})", r["numpy"], r["in_place"])


if __name__ == "__main__":
    main()
