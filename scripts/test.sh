#!/usr/bin/env bash
# The whole test suite: sets up, builds everything (library, tools, tests,
# benchmarks), and runs every test with CTest.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BELLMAN_BUILD_DIR:-$root/build}

"$root/scripts/build.sh"
ctest --test-dir "$build_dir" --output-on-failure --parallel "$(nproc)" --timeout 600
