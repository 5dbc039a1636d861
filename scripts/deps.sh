#!/usr/bin/env bash
# Installs the Debian packages uavplan needs to build, test and run, only when one is missing.
# Sourced by run.sh and test.sh; the one list of the project's system dependencies.
set -euo pipefail

UAVPLAN_PACKAGES=(
  g++ cmake make pkg-config
  nlohmann-json3-dev   # JSON scenarios and results
  libcli11-dev         # command line
  libgdal-dev          # raster elevation models
  libgtest-dev         # unit tests
  libbenchmark-dev     # benchmarks
  libnlopt-cxx-dev     # continuous refinement (SLSQP)
  python3-matplotlib   # figures of `uavplan experiment` / `uavplan plot` (scripts/plots)
  clang libfuzzer-14-dev libomp-dev  # fuzz targets (scripts/fuzz.sh, docs/reliability.md)
  clang-format python3  # style checks run by ctest (scripts/check_format.sh, function_sizes.py)
)

uavplan_install_deps() {
  local missing=()
  for p in "${UAVPLAN_PACKAGES[@]}"; do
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
