#!/usr/bin/env bash
# ctest Python.pip_install: `pip install --no-build-isolation .` and `pip wheel --no-build-isolation .` with
# Debian's pip, setuptools and wheel (no index), into a venv made with --system-site-packages in the build folder,
# then the installed package (not the build tree's) computes an exact module.
# Usage: pip_install.sh PYTHON SOURCE_DIR BUILD_DIR   (BUILD_DIR: the configured CMake build whose module is reused)
set -euo pipefail
python=$1 source=$2 build=$3
work="$build/pip-install"
rm -rf "$work"
mkdir -p "$work"
"$python" -m venv --system-site-packages "$work/venv"
pip=("$work/venv/bin/python" -m pip --disable-pip-version-check --no-input)
export CONFORMOD_CMAKE_BUILD_DIR="$build" CONFORMOD_SETUPTOOLS_BUILD_BASE="$work/setuptools" PIP_NO_INDEX=1
unset PYTHONPATH
"${pip[@]}" wheel --no-build-isolation --no-deps -w "$work/wheels" "$source"
wheel=$(ls "$work"/wheels/conformod-*.whl)
contents=$("$work/venv/bin/python" -m zipfile -l "$wheel")
for module in _conformod. _conformod_inline_openmp. __init__.py dask.py results.py _conformod.pyi py.typed; do
  grep -qF "conformod/$module" <<<"$contents" || { echo "the wheel lacks conformod/$module" >&2; exit 1; }
done
"${pip[@]}" install --no-build-isolation --no-deps "$source"
cd "$work"  # not the source tree: the import must find the installed package
"$work/venv/bin/python" - "$work/venv" <<'PY'
import os, sys
import conformod as cm
venv = os.path.realpath(sys.argv[1])
assert os.path.realpath(cm.__file__).startswith(venv), f"conformod imported from {cm.__file__}, not the venv"
g = cm.rectangle(2.0, 1.0, 8, 4)
r = cm.module(g.V, g.F, corners=g.corners)
lo, hi = r.bounds
assert abs(r.module - 0.5) < 1e-10 and lo <= 0.5 <= hi, (r.module, r.bounds)
print("installed", cm.__file__, "module of the 2 x 1 rectangle:", r.module, r.bounds)
PY
