"""The build of hrc's Python package (pyproject.toml): the compiled module by hrc's own CMake project.

As pybind11's cmake_example does: setuptools' build_ext configures CMakeLists.txt with -DHRC_PYTHON=ON and
builds the module's target alone (and the libraries it links: not the tests, the CLI, the benchmarks or the
study server), in Release, as a unity build (as CI builds: fewer, larger translation units, a fresh build
sooner), on every core; with GLPK's allocator, as the CMake project's HRC_WITH_GLPK has it by default (GLPK
required). The compiled _hrc and the shipped layouts (hrc/data/layouts, -DHRC_PYTHON_BUNDLE_DATA=ON) go into
the package beside its Python files, so a wheel needs neither the source tree nor a share/hrc.

Everything is built under build-pip/ (git-ignored), the only folder this adds to the source tree; a
developer's CMake build/ is not read or touched. CMAKE_ARGS adds CMake options (-DHRC_WITH_GLPK=OFF without
GLPK, -DCMAKE_CXX_COMPILER_LAUNCHER=ccache), CMAKE_BUILD_PARALLEL_LEVEL sets the number of jobs.
"""

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCE = Path(__file__).resolve().parent
BUILD = SOURCE / "build-pip"


def cmake_project():
    """(version, description) of CMakeLists.txt's project(hrc VERSION ... DESCRIPTION "..."), their one source."""
    text = (SOURCE / "CMakeLists.txt").read_text()
    found = re.search(r'project\(\s*hrc\s+VERSION\s+([0-9][0-9.]*)\s+DESCRIPTION\s+"([^"]*)"', text)
    if not found:
        raise RuntimeError("setup.py: CMakeLists.txt has no project(hrc VERSION ... DESCRIPTION \"...\") to read")
    return found.group(1), found.group(2)


def cmake(args, doing):
    try:
        subprocess.run(["cmake"] + args, check=True)
    except FileNotFoundError:
        sys.exit("setup.py: hrc's module is built with CMake (3.25 or later), which is not on PATH")
    except subprocess.CalledProcessError as failed:
        sys.exit("setup.py: %s failed (cmake's exit status %d; its output is above)" % (doing, failed.returncode))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        if self.inplace or self.editable_mode:
            # The module would be built into python/hrc/, without the layouts beside it.
            sys.exit("setup.py: hrc has no editable install (pip install -e) or in-place build: for a working "
                     "tree, build with CMake and use build/python (docs/python.md \"Build and install\")")
        module = Path(self.get_ext_fullpath(ext.name)).resolve()  # build_lib/hrc/_hrc.<EXT_SUFFIX>
        build = Path(self.build_temp).resolve()
        args = ["-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_UNITY_BUILD=ON", "-DHRC_PYTHON=ON",
                "-DHRC_PYTHON_BUNDLE_DATA=ON", "-DHRC_BUILD_TESTS=OFF", "-DHRC_BUILD_APPS=OFF",
                "-DHRC_BUILD_BENCHMARKS=OFF",
                # The interpreter itself, not a virtual environment's link to it: the same in every venv.
                "-DPython3_EXECUTABLE=" + os.path.realpath(sys.executable)]
        try:  # the pybind11 of the build's environment (an isolated build's is not the system's)
            import pybind11
            args.append("-Dpybind11_DIR=" + pybind11.get_cmake_dir())
        except ImportError:
            pass
        args += shlex.split(os.environ.get("CMAKE_ARGS", ""))
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(self.parallel or len(os.sched_getaffinity(0)))
        # An earlier build's other CMAKE_ARGS must not stay in the cache: with other arguments than the
        # last configure's, the cache is made anew (--fresh). Not every time: a fresh configure has
        # everything compiled again.
        configure = ["-S", str(SOURCE), "-B", str(build)] + args
        last = build / "hrc-setup-arguments.txt"
        fresh = ["--fresh"] if last.is_file() and last.read_text() != "\n".join(configure) else []
        cmake(fresh + configure, "configuring hrc's CMake project")
        last.write_text("\n".join(configure))
        cmake(["--build", str(build), "--target", "hrc_python", "-j", jobs], "building the module _hrc")
        # The package CMake assembled in its build tree (python/CMakeLists.txt): the module and the layouts.
        package = build / "python" / "hrc"
        if not (package / module.name).is_file():
            raise RuntimeError("setup.py: CMake built no %s in %s" % (module.name, package))
        module.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(package / module.name, module)
        shutil.rmtree(module.parent / "data", ignore_errors=True)
        shutil.copytree(package / "data", module.parent / "data")


version, description = cmake_project()
BUILD.mkdir(exist_ok=True)  # egg_info's folder must be there
setup(
    version=version,
    description=description,
    ext_modules=[Extension("hrc._hrc", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    # Not setuptools' build/ and hrc.egg-info in the source tree: build/ is where developers build with CMake.
    options={"build": {"build_base": str(BUILD)}, "egg_info": {"egg_base": str(BUILD)}},
)
