#!/usr/bin/env bash
# The one list of the project's Debian packages, in three sets, and the function that installs a
# set's missing packages. Sourced by run.sh (build), test.sh (build + test) and the sanitizer /
# fuzz scripts (build + test + toolchain). A fresh Debian 12 machine needs nothing else.
set -euo pipefail

# Building and running the program and the library.
UAVPLAN_PACKAGES_BUILD=(
  g++ cmake make pkg-config
  nlohmann-json3-dev   # JSON scenarios and results
  libcli11-dev         # command line
  libgdal-dev          # raster elevation models
  libzip-dev           # zip archives checked before GDAL reads them (the GDAL module)
  libnlopt-cxx-dev     # continuous refinement (SLSQP)
  python3-matplotlib   # figures of `uavplan experiment` / `uavplan plot` (scripts/plots)
  libjs-three          # three.js inlined into the page of `uavplan view` (docs/view.md)
  python3-dev pybind11-dev python3-numpy  # the Python module uavplan (python/, docs/python.md)
)

# The test suite and the benchmarks (./test.sh).
UAVPLAN_PACKAGES_TEST=(
  libgtest-dev         # unit tests
  libbenchmark-dev     # benchmarks
  clang-format python3  # style checks run by ctest (scripts/check_format.sh, function_sizes.py)
  chromium             # headless browser test of `uavplan view` (tests/view_browser_test.py)
  python3-pytest       # the Python suite (python/tests, ctest python_pytest)
  python3-gdal         # the independent tile reader of scripts/measure/mosaic_check.py
)

# The sanitizer and fuzz jobs (scripts/sanitize.sh, scripts/fuzz.sh, docs/reliability.md).
UAVPLAN_PACKAGES_TOOLCHAIN=(
  clang libfuzzer-14-dev libomp-dev
)

# uavplan_install_deps [build|test|toolchain]: installs what the set needs (each set includes the
# ones before it) and is missing; does nothing when all are installed.
uavplan_install_deps() {
  local set="${1:-test}"
  local wanted=("${UAVPLAN_PACKAGES_BUILD[@]}")
  case "$set" in
    build) ;;
    test) wanted+=("${UAVPLAN_PACKAGES_TEST[@]}") ;;
    toolchain) wanted+=("${UAVPLAN_PACKAGES_TEST[@]}" "${UAVPLAN_PACKAGES_TOOLCHAIN[@]}") ;;
    *) echo "uavplan_install_deps: unknown set '$set' (build, test or toolchain)" >&2; return 2 ;;
  esac
  local missing=()
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    return 0
  fi
  echo "uavplan: installing ${missing[*]}" >&2
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

uavplan_build() {
  local dir="$1"
  shift
  cmake -S "$UAVPLAN_ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  cmake --build "$dir" -j "$(nproc)"
}

# `batch` across MPI ranks (uavplan-mpi, optional in the build) and its mpirun tests.
UAVPLAN_PACKAGES_TEST+=(libopenmpi-dev openmpi-bin)

# PROJ's C API and its EGM96 geoid grid (terrain.vertical_datum, mission.altitude_datum; the GDAL
# module links PROJ).
UAVPLAN_PACKAGES_BUILD+=(libproj-dev proj-data)
