"""optimark.archive: one layout for many captures, judged on captures it has not seen, on Dask.

    import optimark.archive as archive
    rows = archive.evaluate(["a.c3d", "b.c3d", "c.c3d"], methods=["qr", "optimized"],
                            counts=[10, 20], stabilize="auto")      # Dask's local scheduler
    lay = archive.layout(paths, 20, method="optimized")
    lay.selected_, lay.to_json()

    from distributed import Client
    rows = archive.evaluate(paths, client=Client("tcp://host:8786"))  # a cluster

    python3 -m optimark.archive evaluate --inputs a.c3d,b.c3d,c.c3d --folds by-input \\
        --scheduler tcp://host:8786 --json out.json

evaluate() is `optimark evaluate --inputs ... --folds by-input` (include/optimark/eval/by_input.hpp)
and its JSON is that command's, byte for byte. The work is a Dask graph:
  1. per capture, a task reads the file on the worker and prepares it (its own gap filling,
     stabilisation and rest frame): InputStatistics bytes, O(frames x markers), which stay on
     the workers;
  2. per method, per random draw and per choice (0: on every capture; 1 + c: without capture c),
     a task chooses the layouts at every K (a method's Ks share one path: greedy's forward path,
     the optimiser's exchange);
  3. one task turns the choices into the rows and the document.
Only the document (text) comes back to the client; the client never reads a capture. Every task
is a library call on bytes (python/archive_module.cpp), so the result does not depend on the
number of workers or on the order in which they finish; a worker lost mid-run has its tasks
rerun by the scheduler from the files. Dask does the scheduling; optimark has none of its own.
"""
import argparse
import json
import os
import sys
import threading
import time

from . import _optimark

__all__ = ["evaluate", "evaluate_json", "layout", "PooledLayout", "main"]

# ---- the tasks (module-level functions: Dask ships them to the workers by name) ---------------

_lock = threading.Lock()
_prepared_cache = {}  # per process: the prepared evaluation of the request in progress


_tuned = []


def _tune():
    """Once per process: glibc's thresholds where Dask's nanny set MALLOC_TRIM_THRESHOLD_
    (python/archive_module.cpp says why: a 10x slower document task without)."""
    if not _tuned:
        _tuned.append(_optimark._tune_worker_malloc())


def _statistics(path, source, stride, options):
    _tune()
    return _optimark._input_statistics(path, source, stride, options)


def _prepared(key, stats, request):
    _tune()
    with _lock:
        prepared = _prepared_cache.get(key)
        if prepared is None:
            _prepared_cache.clear()  # one request at a time per process: its memory is bounded
            prepared = _optimark._ByInput(list(stats), request)
            _prepared_cache[key] = prepared
        return prepared


def _choose(key, stats, request, method, draw, choice):
    return _prepared(key, stats, request).choose(method, draw, choice)


def _document(key, stats, request, chosen):
    return _prepared(key, stats, request).document(chosen)


def _pooled_layout(stats, method, n_markers, fixed, forbidden, min_spacing, stride, threads,
                   common_markers=False):
    _tune()
    return _optimark._pooled_layout(list(stats), method, n_markers, list(fixed), list(forbidden),
                                    float(min_spacing), stride, threads, bool(common_markers))


# ---- the graph -------------------------------------------------------------------------------

def _preprocess_options(fill_gaps=0, fill_method="linear", stabilize="none", regions=None,
                        regions_by_prefix=False, rank=0):
    return {"fill_gaps": int(fill_gaps), "fill_method": fill_method, "stabilize": stabilize,
            "regions": os.path.abspath(regions) if regions else "",
            "regions_by_prefix": bool(regions_by_prefix), "rank": int(rank)}


def _statistics_tasks(paths, stride, options):
    from dask import delayed
    paths = list(paths)
    if not paths:
        raise ValueError("[optimark.archive.inputs] no capture given")
    # Each worker opens the file itself (the absolute path: a worker's working directory may
    # differ); the path as given names it in the results, as the CLI's do.
    return [delayed(_statistics, pure=True)(os.path.abspath(p), p, int(stride), options)
            for p in paths]


def _compute(graph, client, progress, parts=()):
    """The value of `graph` on `client` (a distributed.Client) or, with None, Dask's local
    threaded scheduler (the library releases the GIL). `parts`: the delayed pieces the graph is
    made of, whose completion a distributed run reports (one line per tenth, on stderr)."""
    import dask
    if client is None:
        if progress:
            from dask.diagnostics import ProgressBar
            with ProgressBar(out=sys.stderr):
                return dask.compute(graph, scheduler="threads")[0]
        return dask.compute(graph, scheduler="threads")[0]
    future = client.compute(graph)
    if progress and parts:
        from distributed import as_completed
        pieces = client.compute(list(parts))  # the same keys as inside `graph`: computed once
        total, done, shown = len(pieces), 0, -1
        start = time.time()
        for _ in as_completed(pieces):
            done += 1
            if done * 10 // total != shown:
                shown = done * 10 // total
                print(f"optimark.archive: {done}/{total} tasks done ({time.time() - start:.1f} s)",
                      file=sys.stderr, flush=True)
    return future.result()


def evaluate_json(paths, methods=None, counts=(6, 10, 15, 20), nested=True, client=None, stride=5,
                  ridge=1e-6, draws=20, seed=1, fixed=(), forbidden=(), min_spacing=0.0,
                  symmetric_pairs=False, region_minimum=False, no_symmetry=False,
                  no_region_minimum=False, credit="", fill_gaps=0, fill_method="linear",
                  stabilize="none", regions=None, regions_by_prefix=False, rank=0, common_markers=False,
                  progress=False):
    """The JSON text of `optimark evaluate --inputs PATHS --folds by-input --json` (every option
    has the CLI option's meaning; rank: --input-rank, each capture's low-rank form made on its
    worker, so that less travels; common_markers: --common-markers). At least 2 captures, their
    markers matched by name in any column order; `nested` must be True (by-input holds out each
    capture from the choice of the layout)."""
    from dask import delayed
    if not nested:
        raise ValueError("[optimark.archive.nested] leave-one-capture-out chooses the layout again "
                         "without each capture: nested must be True")
    methods = list(methods) if methods is not None else _optimark.method_names()
    request = {"methods": methods, "counts": [int(k) for k in counts], "draws": int(draws),
               "seed": int(seed), "stride": int(stride), "ridge": float(ridge),
               "fixed": list(fixed), "forbidden": list(forbidden),
               "min_spacing": float(min_spacing), "symmetric_pairs": bool(symmetric_pairs),
               "region_minimum": bool(region_minimum), "no_symmetry": bool(no_symmetry),
               "no_region_minimum": bool(no_region_minimum), "credit": credit, "threads": 1,
               "common_markers": bool(common_markers)}
    options = _preprocess_options(fill_gaps, fill_method, stabilize, regions, regions_by_prefix, rank)
    stats = _statistics_tasks(paths, stride, options)
    from dask.base import tokenize
    key = tokenize([s.key for s in stats], request)
    choices = 1 + len(stats)  # on every capture, then without each one
    chosen = {}
    for name in methods:
        n_draws = int(draws) if name == "random" else 1
        chosen[name] = [[delayed(_choose, pure=True)(key, stats, request, name, d, t)
                         for t in range(choices)] for d in range(n_draws)]
    parts = stats + [t for name in methods for draw in chosen[name] for t in draw]
    return _compute(delayed(_document, pure=True)(key, stats, request, chosen), client, progress, parts)


def evaluate(paths, methods=None, counts=(6, 10, 15, 20), nested=True, client=None, **options):
    """The rows ("results") of `optimark evaluate --inputs PATHS --folds by-input --json`, as
    dicts; evaluate_json() gives the whole document. Options as evaluate_json()."""
    text = evaluate_json(paths, methods=methods, counts=counts, nested=nested, client=client, **options)
    return json.loads(text)["results"]


class PooledLayout:
    """A layout chosen on several captures pooled (layout()): what MarkerSelector holds after
    fit() (selected_, selected_indices_, note_) and the layout JSON (to_json())."""

    def __init__(self, names, indices, note, text):
        self.selected_ = list(names)
        self.selected_indices_ = list(indices)
        self.note_ = note
        self._json = text

    def get_selected_markers(self):
        return list(self.selected_)

    def to_json(self):
        return self._json

    def __repr__(self):
        return f"PooledLayout({len(self.selected_)} markers: {self.selected_!r})"


def layout(paths, n_markers, method="optimized", client=None, stride=5, fixed=(), forbidden=(),
           min_spacing=0.0, fill_gaps=0, fill_method="linear", stabilize="none", regions=None,
           regions_by_prefix=False, rank=0, threads=1, common_markers=False, progress=False):
    """n_markers markers chosen by `method` on every capture of `paths` pooled, each prepared on
    its own and its displacements taken from its own rest frame (`optimark layout --inputs
    PATHS --method METHOD --target-count N`): a PooledLayout."""
    from dask import delayed
    options = _preprocess_options(fill_gaps, fill_method, stabilize, regions, regions_by_prefix, rank)
    stats = _statistics_tasks(paths, stride, options)
    graph = delayed(_pooled_layout, pure=True)(stats, method, int(n_markers), list(fixed),
                                               list(forbidden), float(min_spacing), int(stride),
                                               int(threads), bool(common_markers))
    return PooledLayout(*_compute(graph, client, progress, stats))


# ---- python3 -m optimark.archive --------------------------------------------------------------

def _split(text):
    return [s for s in (text or "").split(",") if s]


def _write_atomically(path, text):
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)
    os.replace(tmp, path)


def _client(args):
    if args.scheduler:
        from distributed import Client
        return Client(args.scheduler), None
    if args.workers:
        from distributed import Client, LocalCluster
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
        return Client(cluster), cluster
    return None, None


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m optimark.archive",
                                description="optimark evaluate / layout over many captures, on Dask")
    sub = p.add_subparsers(dest="command", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--inputs", required=True, help="captures FILE,FILE,... (read by the workers)")
    common.add_argument("--scheduler", help="a Dask scheduler's address, e.g. tcp://host:8786 "
                                            "(default: Dask's local scheduler)")
    common.add_argument("--workers", type=int, default=0,
                        help="start a LocalCluster of N worker processes on loopback instead")
    common.add_argument("--stride", type=int, default=5)
    common.add_argument("--regions")
    common.add_argument("--regions-by-prefix", action="store_true")
    common.add_argument("--stabilize", default="none")
    common.add_argument("--fill-gaps", type=int, default=0)
    common.add_argument("--fill-method", default="linear", choices=["linear", "cubic"])
    common.add_argument("--fixed", default="")
    common.add_argument("--forbidden", default="")
    common.add_argument("--min-spacing", type=float, default=0.0)
    common.add_argument("--input-rank", type=int, default=0,
                        help="each capture's best rank-R form, made on its worker (0 = exact)")
    common.add_argument("--common-markers", action="store_true",
                        help="pool on the markers every capture has (else a missing marker is an error)")
    common.add_argument("--json", dest="json_out")
    common.add_argument("--quiet", "-q", action="store_true")
    e = sub.add_parser("evaluate", parents=[common], help="leave-one-capture-out evaluation")
    e.add_argument("--folds", default="by-input", choices=["by-input"])
    e.add_argument("--nested", action="store_true", help="(implied by --folds by-input)")
    e.add_argument("--counts", default="6,10,15,20")
    e.add_argument("--methods", default=",".join(_optimark.method_names()))
    e.add_argument("--ridge", type=float, default=1e-6)
    e.add_argument("--draws", type=int, default=20)
    e.add_argument("--seed", type=int, default=1)
    e.add_argument("--symmetric-pairs", action="store_true")
    e.add_argument("--region-minimum", action="store_true")
    e.add_argument("--no-symmetry", action="store_true")
    e.add_argument("--no-region-minimum", action="store_true")
    e.add_argument("--credit", default="")
    lay = sub.add_parser("layout", parents=[common], help="one layout on the captures pooled")
    lay.add_argument("--method", default="optimized")
    lay.add_argument("--target-count", type=int, required=True)
    args = p.parse_args(argv)
    inputs = _split(args.inputs)
    for path in inputs:
        if args.json_out and os.path.exists(args.json_out) and os.path.samefile(path, args.json_out):
            print(f"python3 -m optimark.archive: error: [optimark.cli.output_is_input] --json "
                  f"{args.json_out} names an input", file=sys.stderr)
            return 2
    common_options = dict(stride=args.stride, fixed=_split(args.fixed), forbidden=_split(args.forbidden),
                          min_spacing=args.min_spacing, fill_gaps=args.fill_gaps,
                          fill_method=args.fill_method, stabilize=args.stabilize,
                          regions=args.regions, regions_by_prefix=args.regions_by_prefix,
                          rank=args.input_rank, common_markers=args.common_markers,
                          progress=not args.quiet)
    client = cluster = None
    try:
        client, cluster = _client(args)
        if args.command == "evaluate":
            counts = []
            for c in _split(args.counts):
                if not c.isdigit() or int(c) < 1:
                    raise ValueError(f"[optimark.cli.counts] --counts must be positive integers, got '{c}'")
                counts.append(int(c))
            text = evaluate_json(inputs, methods=_split(args.methods), counts=counts, client=client,
                                 ridge=args.ridge, draws=args.draws, seed=args.seed,
                                 symmetric_pairs=args.symmetric_pairs,
                                 region_minimum=args.region_minimum, no_symmetry=args.no_symmetry,
                                 no_region_minimum=args.no_region_minimum, credit=args.credit,
                                 **common_options)
        else:
            text = layout(inputs, args.target_count, method=args.method, client=client,
                          **common_options).to_json()
    except ValueError as err:
        print(f"python3 -m optimark.archive: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"python3 -m optimark.archive: error: {err}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    if args.json_out:
        _write_atomically(args.json_out, text)
        if not args.quiet:
            print(f"python3 -m optimark.archive: wrote {args.json_out}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    # Run the package's module, not this __main__ copy, so that the tasks Dask ships to the
    # workers are named optimark.archive._choose etc., which a worker can import.
    from optimark import archive as _archive
    sys.exit(_archive.main())
