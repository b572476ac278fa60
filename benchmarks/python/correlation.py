#!/usr/bin/env python3
"""The Python call of optimark.correlation against numpy.corrcoef, on one array, in one run.

    PYTHONPATH=build/python python3 benchmarks/python/correlation.py [--markers 141] [--frames 6000]

Prints the median (and best) of N wall times per call (one kernel thread, double) of
  optimark.correlation(F-ordered (T, M, 3) array, metric="per-axis")  (read in place)
  optimark.correlation(C-ordered array, numpy's default)               (read in place, gathered as packed)
  numpy.corrcoef per axis                                              (Debian's numpy)
Compare the first with bench_correlation's BM_CorrelationOptimized<double>/markers:M/frames:T
(the same kernel, from C++), run on the same machine:
  build/benchmarks/bench_correlation --benchmark_filter='BM_CorrelationOptimized<double>/markers:141/frames:6000'
--smoke runs one tiny call of each (the test suite's check that the script works).
"""
import argparse
import time

import numpy as np

import optimark

ap = argparse.ArgumentParser()
ap.add_argument("--markers", type=int, default=141)
ap.add_argument("--frames", type=int, default=6000)
ap.add_argument("--repeats", type=int, default=30)
ap.add_argument("--smoke", action="store_true")
a = ap.parse_args()
if a.smoke:
    a.markers, a.frames, a.repeats = 8, 64, 1

rng = np.random.default_rng(0x5eed)
t = np.arange(a.frames)[:, None, None]
pos = 1000 * rng.random((1, a.markers, 3)) + 10 * rng.random((1, a.markers, 3)) * np.sin(
    0.01 * t + 6.283 * rng.random((1, a.markers, 3))) + rng.random((a.frames, a.markers, 3))
c_order = np.ascontiguousarray(pos)
f_order = np.asfortranarray(pos)


def best(f):
    f()  # warm: the kernel's workspace, numpy's caches
    times = []
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    times.sort()
    return times[len(times) // 2], times[0]


def show(label, t, ref=None):
    extra = f"   ({t[0] / ref[0]:.1f}x optimark in place)" if ref else ""
    print(f"  {label:34s} median {t[0] * 1e3:8.3f} ms   best {t[1] * 1e3:8.3f} ms{extra}")


in_place = best(lambda: optimark.correlation(f_order, metric="per-axis", threads=1))
copied = best(lambda: optimark.correlation(c_order, metric="per-axis", threads=1))
numpy = best(lambda: [np.corrcoef(c_order[:, :, k], rowvar=False) for k in range(3)])
print(f"{a.markers} markers x {a.frames} frames, double, one thread, {a.repeats} calls "
      f"({optimark.kernel_description()}):")
show("optimark.correlation, in place", in_place)
show("optimark.correlation, C order", copied, in_place)
show("numpy.corrcoef x 3", numpy, in_place)
