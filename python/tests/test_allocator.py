"""optimark.tune_allocator(): the CLI's allocator settings for a Python process (support/allocator.hpp).

Each case runs in a fresh interpreter, since the settings are the process's: they are taken
where the user set none, left alone where MALLOC_*_ says otherwise, and change no result.
"""
import json
import os
import subprocess
import sys

SCRIPT = r"""
import json, sys
import optimark
tuned = optimark.tune_allocator() if sys.argv[1] == "tune" else None
p, names, rate = optimark.synthesize_dense(2600, 24, 5)  # frame space (above 2048 markers)
rows = optimark.evaluate(p, names, methods=["qr", "variance"], counts=[6], nested=True, stride=1)
print(json.dumps({"tuned": tuned, "rows": rows}, sort_keys=True))
"""


def run(mode, **env):
    e = dict(os.environ)
    for v in ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "MALLOC_ARENA_MAX", "MALLOC_TOP_PAD_"):
        e.pop(v, None)
    e.update(env)
    out = subprocess.run([sys.executable, "-c", SCRIPT, mode], env=e, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_tune_allocator_changes_no_result_and_respects_the_user():
    plain = run("plain")
    tuned = run("tune")
    assert tuned["tuned"] is True
    assert tuned["rows"] == plain["rows"]
    assert len(plain["rows"]["results"]) == 2
    user = run("tune", MALLOC_ARENA_MAX="4")
    assert user["tuned"] is False
    assert user["rows"] == plain["rows"]
