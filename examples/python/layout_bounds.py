#!/usr/bin/env python3
"""How low could any layout go? Two lower bounds beside `optimark evaluate --nested`.

    optimark evaluate --input take.csv --counts 6,10,15,20 --nested --json take.json
    PYTHONPATH=build/python python3 examples/python/layout_bounds.py --json take.json \\
        [--capture take.csv | --builtin] [--methods variance,qr,kmedoids,farthest] [-q]

Both bounds answer "is a method that beats the best baseline by 10 % out there?" without being
such a method: each looks at the held-out block, which no layout method may.

1. Selection bound (the JSON alone): per K, every outer block reconstructed with the layout of
   whichever of --methods erred least on that block. This is what choosing among those methods
   (the `optimized` recommendation) would reach if its choice were right in every fold.
2. Peeking bound (needs --capture, the file the JSON was made from, or --builtin): per outer
   fold, the layout that minimises that fold's own held-out error, searched for by best-swap
   refinement (one chosen marker for one unchosen, while the held-out error drops) from several
   starts: greedy forward selection on the held-out error, every method's layout for that fold
   in the JSON, and --restarts random layouts (seeded: the same run gives the same numbers).
   Refining the methods' layouts makes it at most the selection bound, block by block. It is a
   bound only up to the search: a better layout may exist (more restarts found lower ones), so
   a peeking bound above 0.9x the best baseline says that 0.9x is out of reach for the layouts
   this search finds, not for every layout.

The protocol (stride, folds, ridge) is read from the JSON's "protocol" and reimplemented here in
numpy (docs/evaluation.md, "Evaluation protocol"); before the peeking bound, the script recomputes
one method's nested error from the JSON's per-fold layouts and stops if it differs from the
JSON's, so the two implementations are checked against each other on every run.

Multi-take JSONs (`--inputs a,b,...`) get the selection bound only.
"""
import argparse
import json
import math
import sys

import numpy as np

BASELINES = ["seed", "random", "farthest", "kmedoids", "qr", "greedy"]


def rows_by_count(doc):
    """{K: {method: row}} of an evaluate JSON, K the requested count."""
    out = {}
    for r in doc["results"]:
        out.setdefault(r.get("requested", r["count"]), {})[r["method"]] = r
    return out


def fold_begin(n, folds):
    """The protocol's contiguous blocks: block b is frames [b n / F, (b + 1) n / F)."""
    return [b * n // folds for b in range(folds + 1)]


def pooled_rmse(block_sse, sizes, markers):
    return math.sqrt(sum(block_sse) / (sum(sizes) * markers))


def selection_bound(rows, methods, sizes, markers):
    """Per block the least squared error among `methods`; returns (pooled RMSE, winner per block)."""
    sse, winners = [], []
    for b, n_b in enumerate(sizes):
        e, m = min((rows[m]["rmse_mm_nested_per_block"][b] ** 2 * n_b * markers, m) for m in methods if m in rows)
        sse.append(e)
        winners.append(m)
    return pooled_rmse(sse, sizes, markers), winners


def protocol_displacements(positions, names, evaluated, stride):
    """Every stride-th frame, frames with a missing evaluated marker dropped, displacements from
    the first kept frame, flattened to (N, 3M) in `evaluated`'s order."""
    idx = [names.index(m) for m in evaluated]
    p = np.asarray(positions, dtype=float)[::stride][:, idx, :]
    p = p[~np.isnan(p).any(axis=(1, 2))]
    return (p - p[0]).reshape(len(p), -1)


class FoldError:
    """The held-out SSE of one outer fold as a function of the layout, from Gram matrices: the
    ridge map fitted on the training blocks (centred, intercept), the error on the test block."""

    def __init__(self, d, begin, end, ridge):
        test = np.arange(begin, end)
        train = np.setdiff1d(np.arange(len(d)), test)
        mean = d[train].mean(0)
        xc = d[train] - mean
        yt = d[test] - mean  # test rows centred with the training mean: the intercept's effect
        self.g = xc.T @ xc
        self.h = yt.T @ yt
        self.ridge = ridge

    def __call__(self, sel):
        c = np.array([3 * j + a for j in sel for a in range(3)])
        gc = self.g[np.ix_(c, c)]
        lam = self.ridge * np.trace(gc) / len(c)
        b = np.linalg.solve(gc + lam * np.eye(len(c)), self.g[c])  # [3K, 3M] map
        # |Yt - Yt[:, c] B|^2 = tr H - 2 <B, H[c, :]> + <B, H[c, c] B>
        return float(np.trace(self.h) - 2 * np.sum(b * self.h[c]) + np.sum(b * (self.h[np.ix_(c, c)] @ b)))


def refine(err, sel, markers):
    """Best-improvement swaps while the error drops; returns (layout, error)."""
    sel = list(sel)
    cur = err(sel)
    while True:
        best = (cur, None)
        for a in range(len(sel)):
            rest = sel[:a] + sel[a + 1:]
            for j in range(markers):
                if j not in sel:
                    v = err(rest + [j])
                    if v < best[0] * (1 - 1e-12):
                        best = (v, (a, j))
        if best[1] is None:
            return sel, cur
        sel[best[1][0]] = best[1][1]
        cur = best[0]


def peeking_fold(err, k, markers, starts, restarts, seed):
    """The least held-out error found: the best start refined, then every random start refined."""
    sel = []
    while len(sel) < k:
        sel.append(min((err(sel + [j]), j) for j in range(markers) if j not in sel)[1])
    best = refine(err, min([sel] + starts, key=err), markers)
    rng = np.random.default_rng(seed)
    for _ in range(restarts):
        found = refine(err, [int(j) for j in rng.choice(markers, k, replace=False)], markers)
        if found[1] < best[1]:
            best = found
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", required=True, help="output of optimark evaluate --nested --json")
    src = ap.add_mutually_exclusive_group()
    src.add_argument("--capture", help="the capture the JSON was made from (e.g. optimark convert --stabilize auto's CSV)")
    src.add_argument("--builtin", action="store_true", help="the JSON is of the built-in capture")
    ap.add_argument("--methods", default="variance,qr,kmedoids,farthest",
                    help="the methods the selection bound chooses among (default: optimized's candidates)")
    ap.add_argument("--restarts", type=int, default=8, help="random starts of the peeking search per fold (default 8)")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    args = ap.parse_args()

    doc = json.load(open(args.json))
    proto = doc["protocol"]
    n, markers, folds = proto["frames_used"], proto["markers_evaluated"], proto["folds"]
    fb = fold_begin(n, folds)
    sizes = [fb[b + 1] - fb[b] for b in range(folds)]
    table = rows_by_count(doc)
    if not all("rmse_mm_nested_per_block" in r for t in table.values() for r in t.values()):
        sys.exit("layout_bounds: the JSON has no nested errors; run optimark evaluate with --nested")
    methods = args.methods.split(",")

    d = None
    if args.capture or args.builtin:
        import optimark
        if args.builtin:
            positions, names, _ = optimark.builtin_capture()
            evaluated = [m for region in optimark.builtin_regions().values() for m in region]
        else:
            positions, names, _ = optimark.read_capture(args.capture)
            evaluated = list(names)
        names = list(names)
        d = protocol_displacements(positions, names, evaluated, proto["stride"])
        if d.shape != (n, 3 * markers):
            sys.exit(f"layout_bounds: the capture gives {d.shape[0]} frames x {d.shape[1] // 3} markers, "
                     f"the JSON {n} x {markers}: not the capture the JSON was made from")
        errs = [FoldError(d, fb[b], fb[b + 1], proto["ridge_relative"]) for b in range(folds)]
        column = {name: j for j, name in enumerate(evaluated)}  # a JSON layout's names -> d's markers
        # The two implementations of the protocol against each other: one method's nested error.
        k0 = min(table)
        m0 = next(m for m in methods + list(table[k0]) if m in table[k0] and "nested_layouts" in table[k0][m])
        row = table[k0][m0]
        mine = pooled_rmse([errs[b]([column[x] for x in row["nested_layouts"][b]]) for b in range(folds)],
                           sizes, markers)
        if abs(mine - row["rmse_mm_nested"]) > 1e-6 * row["rmse_mm_nested"]:
            sys.exit(f"layout_bounds: {m0} K = {k0} nested {mine:.9f} mm recomputed here, {row['rmse_mm_nested']:.9f} "
                     "in the JSON: this script's protocol does not match the JSON's")
        print(f"protocol check: {m0} K = {k0} nested RMSE {mine:.6f} mm recomputed, {row['rmse_mm_nested']:.6f} in the JSON")

    print(f"{'K':>3}  {'best baseline (mm)':>22}  {'selection bound':>17}  {'ratio':>5}  "
          + ("" if d is None else f"{'peeking bound':>13}  {'ratio':>5}  ") + "per block, the least erring method")
    for k in sorted(table):
        t = table[k]
        base = min((t[m]["rmse_mm_nested"], m) for m in BASELINES if m in t)
        sel, winners = selection_bound(t, methods, sizes, markers)
        line = f"{k:3d}  {base[1]:>12} {base[0]:9.3f}  {sel:17.3f}  {sel / base[0]:5.2f}  "
        if d is not None:
            sse = []
            for b in range(folds):
                if not args.quiet:  # the search takes minutes per K on a hundred markers or more
                    print(f"layout_bounds: peeking search, K = {k}, fold {b + 1} of {folds}", file=sys.stderr, flush=True)
                starts = [[column[x] for x in t[m]["nested_layouts"][b]] for m in t
                          if "nested_layouts" in t[m] and len(t[m]["nested_layouts"][b]) == k]
                sse.append(peeking_fold(errs[b], k, markers, starts, args.restarts, seed=1000 * k + b)[1])
            peek = pooled_rmse(sse, sizes, markers)
            line += f"{peek:13.3f}  {peek / base[0]:5.2f}  "
        print(line + " ".join(winners), flush=True)


if __name__ == "__main__":
    main()
