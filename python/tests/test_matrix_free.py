"""10^5 markers through the matrix-free path, in place: peak RSS below a copy of the input."""
import json
import os
import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent("""
    import json, optimark
    def kib(field):
        for line in open("/proc/self/status"):
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    pos, names, rate = optimark.synthesize_dense(100000, 120, seed=3)
    # Reset the peak RSS (VmHWM) to the current RSS: the peak then read is the layout's own.
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    before = kib("VmRSS")
    r = optimark.layout(pos, names, stride=1, refinement=1.0)
    after = kib("VmHWM")
    print(json.dumps({"input_bytes": pos.nbytes, "before": before, "after": after,
                      "markers": len(r.markers), "base": type(pos.base).__name__}))
""")


def test_hundred_thousand_markers_without_a_copy():
    if not os.access("/proc/self/clear_refs", os.W_OK):
        pytest.skip("SKIPPED: /proc/self/clear_refs is not writable here (the peak RSS cannot be reset)")
    out = subprocess.run([sys.executable, "-c", SCRIPT], check=True, capture_output=True, text=True,
                         env=dict(os.environ))
    m = json.loads(out.stdout.strip().splitlines()[-1])
    assert m["base"] == "Capture" and m["markers"] > 0
    grew = m["after"] - m["before"]
    print(f"100000 markers x 120 frames: input {m['input_bytes'] / 2**20:.1f} MiB, peak RSS "
          f"{m['before'] / 2**20:.1f} MiB before the layout, peak {m['after'] / 2**20:.1f} MiB during it "
          f"(+{grew / 2**20:.1f} MiB); {m['markers']} layout markers")
    # A copy of the input alone would add input_bytes; the matrix-free path reads it in place
    # (stride 1, no gaps) and keeps one row of R per cluster.
    assert grew < m["input_bytes"], (grew, m["input_bytes"])
