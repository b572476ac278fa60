#!/usr/bin/env python3
"""`pip install --no-build-isolation .` at the repository root, as a cluster's worker would run
it, then `import optimark` without PYTHONPATH; and `pip install --target DIR .`, then `import
optimark` (and optimark.archive) with PYTHONPATH=DIR.

In a fresh virtual environment that sees Debian's packages (--system-site-packages: numpy,
setuptools), with --no-index so that pip never downloads. Afterwards, from another folder and
with PYTHONPATH unset, the installed module must come from the environment and lay out the
built-in capture exactly as the tool does (the layout report, byte for byte).
Usage: pip_install.py SOURCE_DIR VENV_DIR   (OPTIMARK_CLI: the built tool)
Prints "SKIPPED: ..." and exits 0 where the venv module or pip is missing (python3-venv,
python3-pip).
"""
import os
import shutil
import subprocess
import sys
import tempfile


def main():
    source, venv_dir = sys.argv[1], sys.argv[2]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env.setdefault("CMAKE_BUILD_PARALLEL_LEVEL", "2")
    shutil.rmtree(venv_dir, ignore_errors=True)
    r = subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", venv_dir], capture_output=True, text=True)
    if r.returncode != 0:
        print("SKIPPED: cannot make a virtual environment (apt-get install python3-venv): " + r.stderr.strip()[-300:])
        return 0
    python = os.path.join(venv_dir, "bin", "python")
    if subprocess.run([python, "-m", "pip", "--version"], capture_output=True, env=env).returncode != 0:
        print("SKIPPED: pip is not installed (apt-get install python3-pip)")
        return 0
    subprocess.run([python, "-m", "pip", "install", "--no-build-isolation", "--no-index", "--no-deps", "-q", source],
                   check=True, env=env)
    with tempfile.TemporaryDirectory() as elsewhere:
        report = os.path.join(elsewhere, "layout.json")
        subprocess.run([os.environ["OPTIMARK_CLI"], "layout", "-q", "--json", report], check=True, stdout=subprocess.DEVNULL)
        probe = ("import optimark, sys\n"
                 "print(optimark.__file__)\n"
                 "pos, names, _ = optimark.builtin_capture()\n"
                 "sys.stdout.write(optimark.layout(pos, names).to_json())\n")
        out = subprocess.run([python, "-c", probe], cwd=elsewhere, env=env, check=True, capture_output=True, text=True)
        where, _, text = out.stdout.partition("\n")
        expected = open(report).read()
    prefix = os.path.realpath(venv_dir)
    if not os.path.realpath(where).startswith(prefix):
        print(f"FAILED: optimark imported from {where}, not from the environment {prefix}")
        return 1
    if text != expected:
        print("FAILED: the installed module's layout report differs from the tool's")
        return 1
    print(f"installed: {where}; the built-in layout report equals the tool's ({len(text)} bytes)")
    # --target: the package into a folder of its own (e.g. one a cluster's workers share), then
    # imported from there with PYTHONPATH, the archive's module with it.
    target = os.path.join(venv_dir, "target")
    subprocess.run([python, "-m", "pip", "install", "--no-build-isolation", "--no-index", "--no-deps", "-q",
                    "--target", target, source], check=True, env=env)
    probe = "import optimark, optimark.archive; print(optimark.__file__); print(optimark.archive.__name__)"
    with tempfile.TemporaryDirectory() as elsewhere:
        out = subprocess.run([sys.executable, "-c", probe], cwd=elsewhere, env=dict(env, PYTHONPATH=target),
                             check=True, capture_output=True, text=True)
    where, name = out.stdout.split()
    if not os.path.realpath(where).startswith(os.path.realpath(target)) or name != "optimark.archive":
        print(f"FAILED: with --target, optimark imported from {where}, not from {target}")
        return 1
    print(f"installed with --target: {where}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
