#!/usr/bin/env bash
# Installs every Debian package Bellman builds, tests or benchmarks with.
# Quick when everything is already there: it asks dpkg first and calls apt only for
# what is missing. Needs root (or sudo) only when something must be installed.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev                 # sparse linear algebra (policy evaluation)
  libglpk-dev                   # LP backend: GLPK
  coinor-libclp-dev             # LP backend: COIN-OR CLP
  libceres-dev                  # fitted TD regression
  libboost-program-options-dev  # the bellman command line
  nlohmann-json3-dev            # JSON input and output
  libgtest-dev libgmock-dev     # tests
  libbenchmark-dev              # benchmarks
  clang libclang-rt-14-dev      # fuzzing: libFuzzer and clang's sanitizer runtimes
  libomp-14-dev                 # OpenMP for the clang builds (GCC's comes with it)
  libcairo2-dev                 # pictures (PNG; SVG is written directly)
  libcmark-gfm-dev libcmark-gfm-extensions-dev  # report.md to report.html
  libpugixml-dev                # tests: SVG pictures read back
  python3-dev pybind11-dev      # the Python module
  python3-numpy python3-scipy   # its arrays in and out
  python3-pytest                # its tests
  chromium                      # tests: the report opened in a headless browser
  petsc-dev openmpi-bin libopenmpi-dev  # the distributed engine (--engine petsc) and mpirun
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "setup: installing ${missing[*]}" >&2
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
