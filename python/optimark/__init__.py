"""optimark from Python: numpy in, layouts and evidence out, at C++ speed.

Positions are (frames, markers, 3) float64 or float32 arrays in mm, NaN = missing. Arrays that
read_capture, builtin_capture, synthesize_dense or Capture(...).positions hand out are views of
memory the library owns, and every call uses them in place; any other array is copied once
into the library's layout (see python/optimark_module.cpp). Library errors are ValueError (bad
input) or OSError (the file system said no), their message starting with the stable id, e.g.
"[optimark.region.too_few_frames] ...". Long calls release the GIL.

    import optimark
    positions, names, rate = optimark.read_capture("take.c3d")
    result = optimark.layout(positions, names, target_count=40)
    result.markers, result.clusters, result.to_json()   # the CLI's layout report, byte for byte
    sel = optimark.MarkerSelector(n_markers=20, method="optimized").fit(positions, names)
    sel.selected_, sel.score(positions)                 # held-out RMSE, mm
    rig = optimark.fit_rig(positions, names, layout=result, model="sparse")
    rig.drive(performance, performance_names)           # (T, V, 3) mm
"""
from ._optimark import (Capture, Layout, Rig, __version__, fit_rig, builtin_capture, builtin_regions,
                        correlation, evaluate, kernel_description, layout, method_names,
                        read_capture, synthesize_dense, tune_allocator, write_capture)
from ._optimark import _select
from .selector import MarkerSelector

__all__ = ["Capture", "Layout", "MarkerSelector", "Rig", "fit_rig", "builtin_capture", "builtin_regions",
           "correlation", "evaluate", "kernel_description", "layout", "method_names",
           "read_capture", "synthesize_dense", "tune_allocator", "write_capture", "__version__"]
