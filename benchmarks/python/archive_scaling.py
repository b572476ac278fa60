#!/usr/bin/env python3
"""optimark.archive's throughput through a LocalCluster of 1 and of 2 worker processes, in one run.

    PYTHONPATH=build/python python3 benchmarks/python/archive_scaling.py [--captures 200]
        [--markers 468] [--frames 300] [--stride 5] [--folder /tmp/optimark-archive-bench]

Writes `--captures` synthetic captures (optimark.synthesize_dense, seed i for capture i: a
different face and motion each, standing in for different actors) as C3D files once, then, on a
LocalCluster of W = 1 and W = 2 worker processes (one thread each, loopback):
  layout      archive.layout(paths, 20, method="variance") end to end (statistics, the move,
              one selection on the pooled frames), first, on the fresh cluster;
  statistics  the per-capture tasks: each worker reads its files, stabilises them (--stabilize
              auto) and samples every stride-th frame (InputStatistics, kept on the workers);
              captures per second, and the speed-up of 2 workers over 1;
  merge       pool_inputs on one worker of every capture's statistics (moved there), timed on
              its own, and the bytes moved;
and the client's peak RSS (the client holds futures and the final text, never a capture).
Then the estimate for 10^4 captures on 64 workers from those measured costs.
--smoke: 4 tiny captures, 1 and 2 workers (the test suite's check that the script runs).
"""
import argparse
import os
import resource
import sys
import time

import optimark
import optimark.archive as archive


def client_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def write_captures(folder, n, markers, frames):
    os.makedirs(folder, exist_ok=True)
    paths = []
    for i in range(n):
        p = os.path.join(folder, f"actor{i + 1:05d}_{markers}x{frames}.c3d")
        if not os.path.exists(p):
            pos, names, _ = optimark.synthesize_dense(markers, frames, i + 1)
            optimark.write_capture(p, pos, names)  # (written atomically)
        paths.append(p)
    return paths


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--captures", type=int, default=200)
    ap.add_argument("--markers", type=int, default=468)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--stride", type=int, default=5)
    ap.add_argument("--folder", default="/tmp/optimark-archive-bench")
    ap.add_argument("--smoke", action="store_true")
    a = ap.parse_args()
    if a.smoke:
        a.captures, a.markers, a.frames = 4, 30, 40
        a.folder = os.path.join(a.folder, "smoke")
    from dask import delayed
    from distributed import Client, LocalCluster, wait

    t = time.time()
    paths = write_captures(a.folder, a.captures, a.markers, a.frames)
    print(f"{a.captures} captures of {a.markers} markers x {a.frames} frames in {a.folder} "
          f"({time.time() - t:.1f} s to write or find)")
    options = archive._preprocess_options(stabilize="auto")
    rate = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster, Client(cluster) as client:
            client.run(lambda: __import__("optimark"))  # warm the workers' imports
            t = time.time()
            lay = archive.layout(paths, 20, method="variance", client=client, stride=a.stride,
                                 stabilize="auto")
            print(f"W={workers}: archive.layout(20 markers, variance) end to end {time.time() - t:.2f} s: "
                  f"{lay.selected_[:5]}...")
            client.restart()  # nothing of that run kept: the statistics below are computed anew
            stats = archive._statistics_tasks(paths, a.stride, options)
            t = time.time()
            futures = client.compute(stats)
            wait(futures)
            took = time.time() - t
            rate[workers] = a.captures / took
            sizes = client.gather(client.map(len, futures))
            print(f"W={workers}: statistics {took:.2f} s, {rate[workers]:.1f} captures/s, "
                  f"{sum(sizes) / 1e6:.1f} MB of statistics on the workers "
                  f"({sizes[0] / 1e6:.2f} MB per capture)")
            t = time.time()
            pooled = client.submit(lambda *s: len(optimark._optimark._pooled_layout(
                list(s), "farthest", 1, [], [], 0.0, a.stride, 1)[3]), *futures, pure=False)
            pooled.result()
            print(f"W={workers}: move + pool + a trivial layout (farthest) on one worker: "
                  f"{time.time() - t:.2f} s")
            del futures, pooled
    speedup = rate[2] / rate[1]
    print(f"statistics throughput, 2 workers / 1 worker: {speedup:.2f}x")
    print(f"client peak RSS: {client_rss_mb():.0f} MB")
    per_capture = 1.0 / rate[1]
    print(f"estimate, 10^4 captures on 64 workers: statistics {1e4 * per_capture / 64:.0f} s "
          f"(at {per_capture * 1e3:.0f} ms per capture per worker)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
