#!/usr/bin/env bash
# Installs the Debian 12 packages conformod builds, tests and benchmarks with.
# Idempotent: does nothing when every package is already installed.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libsuitesparse-dev libopenblas-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev
  libcairo2-dev libsqlite3-dev pybind11-dev python3-dev python3-numpy
  python3-pip python3-setuptools python3-wheel python3-venv
  python3-dask
  python3-distributed
  libcpp-httplib-dev
  chromium
  clang-14
  libclang-rt-14-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# The viewer's bundle is built with node + npm (any recent Node.js; Debian's when none is on the PATH).
command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)
[ ${#missing[@]} -eq 0 ] && exit 0
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "installing: ${missing[*]}" >&2
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
