#!/usr/bin/env python3
"""Every optimark header includes only headers of its own stage or an earlier one.

The stages, in pipeline order (include/optimark/optimark.hpp says what each holds):
  core steps 1-9 (the top-level headers but layout.hpp), fast/, clean/, layout.hpp, rig/,
  eval/, select/, compare/, io/, svg/, html/, synth/; version, errors, support/memory, types,
  support/parallel and support/allocator come first (support/ is machinery, not a step: each
  of its headers keeps its place in that order), and support/svd_instance (Eigen alone, opt-in)
  before them. The umbrella headers (fast.hpp, ..., optimark.hpp) only gather their stage and
  are not checked.
Usage: check_stages.py INCLUDE_DIR   (exit 1 and one line per violation)
"""
import os
import re
import sys

CORE = ["svd_instance", "version", "errors", "memory", "types", "parallel", "allocator", "regions", "sample", "covariance", "correlation",
        "displacement", "cluster"]
FOLDERS = ["fast", "clean", None, "rig", "eval", "select", "compare", "io", "svg", "html", "synth"]  # None = layout.hpp
SUPPORT = {"svd_instance", "memory", "parallel", "allocator"}  # support/X.hpp ranks as X in CORE
UMBRELLAS = {"optimark", "support", "fast", "clean", "rig", "eval", "select", "compare", "io", "svg", "html", "synth"}


def rank(rel):
    """(stage, position) of a header path relative to include/optimark."""
    parts = rel.split("/")
    if len(parts) == 1:
        stem = parts[0][:-4]
        if stem == "layout":
            return len(CORE) + FOLDERS.index(None)
        if stem in CORE and stem not in SUPPORT:
            return CORE.index(stem)
        return None  # an umbrella
    if parts[0] == "support" and parts[1][:-4] in SUPPORT:
        return CORE.index(parts[1][:-4])
    return len(CORE) + FOLDERS.index(parts[0])


def main():
    root = os.path.join(sys.argv[1], "optimark")
    bad = []
    for dirpath, _, files in os.walk(root):
        for f in sorted(files):
            if not f.endswith(".hpp"):
                continue
            path = os.path.join(dirpath, f)
            rel = os.path.relpath(path, root).replace(os.sep, "/")
            me = rank(rel)
            if me is None:
                continue
            for line in open(path, encoding="utf-8"):
                m = re.match(r'\s*#\s*include\s+"([^"]+)"', line)
                if not m:
                    continue
                target = os.path.normpath(os.path.join(os.path.dirname(rel), m.group(1))).replace(os.sep, "/")
                them = rank(target)
                if them is None:
                    bad.append(f"{rel}: includes the umbrella {target}")
                elif them > me:
                    bad.append(f"{rel}: includes {target}, a later stage")
    for b in bad:
        print(b)
    print(f"check_stages: {len(bad)} violation(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
