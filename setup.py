"""Builds the Python module with the project's CMake (see pyproject.toml).

The extension optimark._optimark is CMake's target optimark_python (python/CMakeLists.txt),
configured with the library alone (no tool, tests, benchmarks or examples) in a folder under
build-pip/, then copied where setuptools puts extensions. The version is the library's
(include/optimark/version.hpp). CMAKE_BUILD_PARALLEL_LEVEL sets the compile jobs (default: the
cores).
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def version():
    text = (ROOT / "include" / "optimark" / "version.hpp").read_text()
    parts = [re.search(rf"OPTIMARK_VERSION_{p} (\d+)", text).group(1) for p in ("MAJOR", "MINOR", "PATCH")]
    return ".".join(parts)


def build_launcher():
    """The compiler launcher that build/ was configured with (scripts/setup: ccache, its cache in
    build-ccache/), read from build/'s CMake cache, or None. With it, the module's files, which
    build/ compiles with the same flags, come from that cache instead of being compiled again."""
    cache = ROOT / "build" / "CMakeCache.txt"
    if not cache.is_file():
        return None
    found = re.search(r"^CMAKE_CXX_COMPILER_LAUNCHER:[A-Z]*=(.+)$", cache.read_text(), re.M)
    if not found or not shutil.which(found.group(1).split(";")[-1]):
        return None
    return found.group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = Path(self.build_temp).resolve() / "cmake"
        build.mkdir(parents=True, exist_ok=True)
        cxx = os.environ.get("CXX") or shutil.which("clang++") or shutil.which("c++")
        configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     "-DOPTIMARK_BUILD_TESTS=OFF", "-DOPTIMARK_BUILD_BENCHMARKS=OFF",
                     "-DOPTIMARK_BUILD_EXAMPLES=OFF", "-DOPTIMARK_BUILD_APPS=OFF",
                     "-DOPTIMARK_BUILD_PYTHON=ON", "-DOPTIMARK_INSTALL=OFF",
                     f"-DPython3_EXECUTABLE={sys.executable}"]
        if cxx:
            configure.append(f"-DCMAKE_CXX_COMPILER={cxx}")
        launcher = build_launcher()
        if launcher:
            configure.append(f"-DCMAKE_CXX_COMPILER_LAUNCHER={launcher}")
        subprocess.run(configure, check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 2))
        subprocess.run(["cmake", "--build", str(build), "--target", "optimark_python", "-j", jobs], check=True)
        built = sorted((build / "python" / "optimark").glob("_optimark*.so"))
        if not built:
            raise RuntimeError(f"CMake built no optimark/_optimark*.so under {build}")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)


(ROOT / "build-pip").mkdir(exist_ok=True)  # egg_base must exist before egg_info writes there
setup(
    version=version(),
    packages=["optimark"],
    package_dir={"": "python"},
    ext_modules=[Extension("optimark._optimark", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    # Out of build/ (the CMake build of scripts/setup) and out of the package folder.
    options={"build": {"build_base": "build-pip"}, "egg_info": {"egg_base": "build-pip"}},
    zip_safe=False,
)
