"""The README's examples. The Python one (the first ```python block under "From Python") runs
as printed, on the built-in capture written as the face.c3d it reads, and what it says of its
files holds: face.json is `optimark layout --json`'s, byte for byte; face.html is a viewer page.
The C++ one is examples/minimal.cpp, which the tests build and run."""
import re
import subprocess
import sys

import optimark
from conftest import SOURCE


def readme_block(heading, language):
    """The first ```language block of README.md after `heading`."""
    text = (SOURCE / "README.md").read_text(encoding="utf-8")
    section = text[text.index(heading):]
    block = re.search(r"```" + language + r"\n(.*?)```", section, re.S)
    assert block, f"README.md: no ```{language} block under '{heading}'"
    return block.group(1)


def test_readme_python_example(tmp_path, cli):
    code = readme_block("### From Python", "python")
    assert 'read_capture("face.c3d")' in code, "the example no longer reads face.c3d: update this test"
    positions, names, rate = optimark.builtin_capture()
    optimark.write_capture(str(tmp_path / "face.c3d"), positions, names, rate)

    run = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True)
    assert run.returncode == 0, f"the README's example failed:\n{run.stderr}"
    # print(result.markers, ...) and print(sel.selected_, sel.score(...)): 12 names each.
    printed = run.stdout.splitlines()
    assert len(printed) == 2, run.stdout
    assert all(len(re.findall(r"'[^']+'", line.split("]")[0])) == 12 for line in printed), run.stdout

    cli("layout", "--input", "face.c3d", "--target-count", "12", "--json", "cli.json", "-q", cwd=tmp_path)
    assert (tmp_path / "face.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    page = (tmp_path / "face.html").read_text(encoding="utf-8")
    assert page.lstrip().lower().startswith("<!doctype html") and "my capture" in page


def test_readme_cpp_example_is_examples_minimal():
    """"The library in 20 lines" is examples/minimal.cpp (which the tests build and run), but for
    its first comment line, which names the file."""
    shown = readme_block("## The library in 20 lines", "cpp").strip().splitlines()
    source = (SOURCE / "examples" / "minimal.cpp").read_text(encoding="utf-8").strip().splitlines()
    assert shown[0].startswith("// examples/minimal.cpp")
    assert shown[1:] == source[1:], "README.md's C++ example and examples/minimal.cpp differ"
