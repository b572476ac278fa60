"""Shared fixtures: the built tool (OPTIMARK_CLI), the read-only shared data (../shared next to
the source tree, or OPTIMARK_SHARED_DIR), a scratch folder."""
import json
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(__file__).resolve().parents[2]


def shared_dir():
    return pathlib.Path(os.environ.get("OPTIMARK_SHARED_DIR", SOURCE.parent / "shared"))


def shared_file(folder, name):
    """A file of ../shared/data/<folder>, or the test skipped when the shared data are absent."""
    p = shared_dir() / "data" / folder / name
    if not p.exists():
        pytest.skip(f"SKIPPED: {p} absent (the shared data)")
    return p


@pytest.fixture
def animface():
    """Path of an AnimFace take (CC BY-SA 4.0, ../shared/data/animface-mocap/SOURCE.md)."""
    return lambda name="JawMoCap.ma": shared_file("animface-mocap", name)


@pytest.fixture
def c3d_sample():
    return lambda name: shared_file("c3d-samples", name)


@pytest.fixture
def cli():
    """Runs the optimark tool (in `cwd`, default the current folder); returns its
    CompletedProcess (check=True)."""
    tool = os.environ.get("OPTIMARK_CLI")
    if not tool or not os.path.exists(tool):
        pytest.skip("SKIPPED: the optimark tool is not built (OPTIMARK_CLI)")

    def run(*args, cwd=None):
        return subprocess.run([tool, *map(str, args)], check=True, capture_output=True, text=True, cwd=cwd)
    return run


def read_json(path):
    with open(path) as f:
        return json.load(f)
