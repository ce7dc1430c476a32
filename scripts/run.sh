#!/usr/bin/env bash
# The main job: sets up, builds `bellman`, then runs it. With no arguments it solves
# the course's FrozenLake 8x8 by value iteration; any arguments are passed to bellman
# instead (for example: scripts/run.sh solve --algorithm policy-iteration).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BELLMAN_BUILD_DIR:-$root/build}

"$root/scripts/build.sh" bellman >&2
if [ $# -eq 0 ]; then set -- solve --world frozenlake8x8; fi
exec "$build_dir/tools/bellman" "$@"
