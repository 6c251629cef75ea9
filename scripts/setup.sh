#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Installs the Debian 12 packages aat needs (idempotent; run as root; no
# network besides Debian's package mirrors) and builds the project.
#   scripts/setup.sh            install + configure + build into ./build
#   AAT_BUILD_DIR=dir scripts/setup.sh
#   AAT_CMAKE_ARGS="-DAAT_SANITIZE=ON" scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${AAT_BUILD_DIR:-build}"

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libceres-dev libgoogle-glog-dev libgflags-dev
  libopencv-dev libflann-dev libproj-dev proj-data libgeographiclib-dev
  libyaml-cpp-dev libcli11-dev libexiv2-dev libsqlite3-dev sqlite3 libgdal-dev
  libgtest-dev libgmock-dev clang-format
  clang libclang-rt-14-dev
  colmap python3 python3-numpy python3-matplotlib
  gdal-bin chromium
)
# Open MPI for `mpirun -n N aat run` (docs/cluster.md) and its test; aat
# builds without it (AAT_MPI_PACKAGES=1: scripts/test.sh).
if [ "${AAT_MPI_PACKAGES:-0}" = 1 ]; then
  PACKAGES+=(openmpi-bin libopenmpi-dev)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

# -Werror when asked (AAT_WERROR=ON, as scripts/test.sh does) or under CI;
# otherwise the build folder keeps its setting, so the demo after the tests
# does not rebuild everything.
WERROR_ARG=()
if [ -n "${AAT_WERROR:-}" ]; then
  WERROR_ARG=(-DAAT_WERROR="$AAT_WERROR")
elif [ "${CI:-}" = "true" ]; then
  WERROR_ARG=(-DAAT_WERROR=ON)
fi
# Further cmake arguments, e.g. AAT_CMAKE_ARGS="-DAAT_SANITIZE=ON"
# (scripts/test.sh --sanitize).
read -r -a EXTRA_ARGS <<< "${AAT_CMAKE_ARGS:-}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "${WERROR_ARG[@]}" \
  "${EXTRA_ARGS[@]}"
cmake --build "$BUILD_DIR" -j"$(nproc)"
echo "setup: built $BUILD_DIR/pipeline/aat"
