"""The build steps pyproject.toml's setuptools backend runs: the extension `shoal._shoal` is built
by the project's CMake (the same targets as `cmake --build --preset release`), and the shipped
maps are copied into the package so that the installed package finds them (io/text_file.h).

Environment:
  SHOAL_CMAKE_BUILD_DIR  the CMake build folder (default: build/wheel under the source tree,
                         kept between builds; with ccache and CCACHE_BASEDIR set to the source
                         tree, a folder at the same depth as build/release reuses its objects)
  SHOAL_CMAKE_ARGS       extra configure arguments, e.g. "-DSHOAL_NATIVE=OFF" for a wheel that
                         runs on other x86-64 CPUs (the default compiles for this machine's)
  CMAKE_BUILD_PARALLEL_LEVEL  build jobs (default: every core)
"""

import glob
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent


class CMakeExtension(Extension):
    """An extension whose sources CMake knows; setuptools only places the built file."""

    def __init__(self, name, target):
        super().__init__(name, sources=[])
        self.target = target


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = Path(os.environ.get("SHOAL_CMAKE_BUILD_DIR") or ROOT / "build" / "wheel")
        for tool in ("cmake", "ninja"):
            if shutil.which(tool) is None:
                raise RuntimeError(f"{tool} not found on PATH; scripts/install_deps.sh installs "
                                   "it (Debian packages cmake and ninja-build)")
        # Release flags as the release preset sets them, so that ccache can share objects with
        # a release build; no tests or benchmarks, only what the module needs.
        configure = ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-G", "Ninja",
                     "-DCMAKE_BUILD_TYPE=Release", "-DSHOAL_BUILD_TESTS=OFF",
                     "-DSHOAL_BUILD_BENCH=OFF", "-DSHOAL_BUILD_PYTHON=ON",
                     f"-DPython3_EXECUTABLE={sys.executable}",
                     *shlex.split(os.environ.get("SHOAL_CMAKE_ARGS", ""))]
        build = ["cmake", "--build", str(build_dir), "--target", ext.target]
        if "CMAKE_BUILD_PARALLEL_LEVEL" not in os.environ:
            build += ["-j", str(os.cpu_count() or 1)]
        subprocess.run(configure, check=True)
        subprocess.run(build, check=True)
        # python/CMakeLists.txt builds the module into <build>/python/shoal.
        built = glob.glob(str(build_dir / "python" / "shoal" / f"{ext.target}*.so"))
        if len(built) != 1:
            raise RuntimeError(f"expected one {ext.target}*.so in {build_dir}/python/shoal after "
                               f"the CMake build, found {built}")
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], dest)


class BuildPyWithMaps(build_py):
    """The package's Python files, plus maps/ copied into shoal/maps: the installed package
    registers its own folder as the data folder on import (shoal/__init__.py)."""

    def run(self):
        super().run()
        maps = ROOT / "maps"
        if not (maps / "fish_maze.txt").is_file():
            raise RuntimeError(f"{maps} has no fish_maze.txt: the maps must ship with the package")
        dest = Path(self.build_lib) / "shoal" / "maps"
        shutil.rmtree(dest, ignore_errors=True)
        shutil.copytree(maps, dest)


# setuptools' own staging folders go beside the CMake builds (build/ is git-ignored), not into
# the root or python/.
(ROOT / "build" / "setuptools").mkdir(parents=True, exist_ok=True)
setup(ext_modules=[CMakeExtension("shoal._shoal", target="_shoal")],
      cmdclass={"build_ext": CMakeBuild, "build_py": BuildPyWithMaps},
      options={"build": {"build_base": str(ROOT / "build" / "setuptools")},
               "egg_info": {"egg_base": str(ROOT / "build" / "setuptools")}})
