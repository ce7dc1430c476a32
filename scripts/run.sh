#!/usr/bin/env bash
# The main job: sets up, builds `bellman`, then runs it. With no arguments it solves
# the course's FrozenLake 8x8 by value iteration (the grids on stdout) and writes the
# whole course study of it into ${BELLMAN_REPORT_DIR:-bellman-report}/ (open
# report.html there); any arguments are passed to bellman instead (for example:
# scripts/run.sh solve --algorithm policy-iteration).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BELLMAN_BUILD_DIR:-$root/build}

"$root/scripts/build.sh" bellman >&2
if [ $# -gt 0 ]; then exec "$build_dir/tools/bellman" "$@"; fi
"$build_dir/tools/bellman" solve --world frozenlake8x8
exec "$build_dir/tools/bellman" report --world frozenlake8x8 \
  --out "${BELLMAN_REPORT_DIR:-bellman-report}"
