"""setuptools build of the Python package `conformod`: the pure-Python files of python/conformod and the compiled
module conformod._conformod (both of its builds), which build_ext makes with the project's own CMake build.

Environment (all optional):
  CONFORMOD_CMAKE_BUILD_DIR  an already configured CMake build folder of this source tree: its two module targets
                             are brought up to date there (nothing is rebuilt if they are) and copied; e.g. `build`
                             after `make build`, which makes the install take seconds
  CONFORMOD_CMAKE_ARGS       extra arguments for a fresh configure (when no build folder is given)
  CONFORMOD_BUILD_JOBS       parallel build jobs (default: the number of CPUs)
  CONFORMOD_SETUPTOOLS_BUILD_BASE  setuptools' own scratch folder (default build-pip)
"""
import glob
import os
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))
MODULE_TARGETS = ["conformod_python", "conformod_python_inline_openmp"]


def project_version():
    text = open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8").read()
    return re.search(r"project\(conformod VERSION ([0-9.]+)", text).group(1)


class CMakeExtension(Extension):
    """The compiled module: no sources for setuptools, CMake builds it."""

    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = os.environ.get("CONFORMOD_CMAKE_BUILD_DIR")
        jobs = os.environ.get("CONFORMOD_BUILD_JOBS", str(os.cpu_count() or 1))
        if build_dir:
            build_dir = os.path.abspath(build_dir)
            if not os.path.isfile(os.path.join(build_dir, "CMakeCache.txt")):
                sys.exit(f"conformod: CONFORMOD_CMAKE_BUILD_DIR={build_dir} is not a configured CMake build folder")
        else:
            build_dir = os.path.abspath(os.path.join(self.build_temp, "cmake"))
            configure = ["cmake", "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
                         "-DCONFORMOD_BUILD_TESTS=OFF", "-DCONFORMOD_BUILD_BENCH=OFF", "-DCONFORMOD_VIEWER=OFF",
                         "-DCONFORMOD_BUILD_PYTHON=ON", f"-DPython3_EXECUTABLE={sys.executable}"]
            if shutil.which("ccache"):
                configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
            configure += os.environ.get("CONFORMOD_CMAKE_ARGS", "").split()
            subprocess.run(configure, check=True)
        subprocess.run(["cmake", "--build", build_dir, "-j", jobs, "--target", *MODULE_TARGETS], check=True)
        built = os.path.join(build_dir, "python", "conformod")
        destination = os.path.dirname(os.path.abspath(self.get_ext_fullpath(ext.name)))
        os.makedirs(destination, exist_ok=True)
        suffix = os.path.splitext(self.get_ext_filename("x"))[1]  # the interpreter's extension suffix, e.g. .so
        modules = [m for stem in ("_conformod", "_conformod_inline_openmp")
                   for m in glob.glob(os.path.join(built, stem + ".*" + suffix))]
        if len(modules) != 2:
            sys.exit(f"conformod: expected the two builds of the compiled module in {built}, found {modules}")
        for module in modules:
            shutil.copy2(module, destination)


build_base = os.environ.get("CONFORMOD_SETUPTOOLS_BUILD_BASE", os.path.join(ROOT, "build-pip"))
os.makedirs(build_base, exist_ok=True)
setup(
    version=project_version(),
    package_dir={"": "python"},
    packages=["conformod"],
    package_data={"conformod": ["py.typed", "*.pyi"]},
    ext_modules=[CMakeExtension("conformod._conformod")],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": build_base}, "egg_info": {"egg_base": build_base}},
    zip_safe=False,
)
