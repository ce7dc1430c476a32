#!/usr/bin/env bash
# Installs what is missing (scripts/setup.sh), configures a Release build in
# ${BELLMAN_BUILD_DIR:-build} and builds the given targets (all when none are given).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BELLMAN_BUILD_DIR:-$root/build}

"$root/scripts/setup.sh"
generator=()
if [ ! -f "$build_dir/CMakeCache.txt" ]; then generator=(-G Ninja); fi
cmake -S "$root" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  ${BELLMAN_CMAKE_ARGS:-} >"${build_dir%/}.configure.log" 2>&1 || {
  cat "${build_dir%/}.configure.log" >&2
  exit 1
}
targets=()
for target in "$@"; do targets+=(--target "$target"); done
cmake --build "$build_dir" --parallel "$(nproc)" "${targets[@]}"
