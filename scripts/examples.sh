#!/usr/bin/env bash
# Installs the build in $1 (default build/) to a temporary prefix and uses it as
# another project would, with that prefix as its only hint: the installed
# headers compile with nothing else on the include path, and each is named in
# <bellman/bellman.h>; examples/ is configured with find_package(Bellman), built
# and run (each program checks its own answers and exits non-zero when they are
# wrong); examples/planning_only/ is configured with Ceres, GLPK, CLP and Eigen
# hidden from find_package, and must link none of them. Any failure fails the
# script. Needs no network.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${1:-$root/build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build_dir" --prefix "$prefix" >"$work/install.log"
compiler=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build_dir/CMakeCache.txt")

echo "examples: $(find "$prefix/include" -name '*.h' | wc -l) headers, $(find "$prefix/lib" -name '*.a' | wc -l) libraries installed" >&2
# Every header, with nothing but the prefix on the include path: one that
# includes a header left out of the package fails here.
(cd "$prefix/include" && find bellman -name '*.h' | sed 's/.*/#include "&"/') >"$work/all_headers.cc"
"$compiler" -std=c++20 -fsyntax-only -I"$prefix/include" "$work/all_headers.cc"
umbrella=$prefix/include/bellman/bellman.h
for header in $(cd "$prefix/include" && find bellman -name '*.h' ! -path bellman/bellman.h); do
  if ! grep -qF "$header" "$umbrella"; then
    echo "examples: $header is installed but bellman/bellman.h neither includes nor names it" >&2
    exit 1
  fi
done

configure() {  # configure SOURCE BUILD [cmake args...]
  local source=$1 build=$2
  shift 2
  cmake -S "$source" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$prefix" "$@" >"$build.configure.log" 2>&1 || {
    cat "$build.configure.log" >&2
    exit 1
  }
  cmake --build "$build" --parallel "$(nproc)" >"$build.build.log" 2>&1 || {
    cat "$build.build.log" >&2
    exit 1
  }
}

configure "$root/examples" "$work/examples"
for program in solve_inventory irl_lake td_inventory; do
  echo "examples: $program" >&2
  "$work/examples/$program"
done

configure "$root/examples/planning_only" "$work/planning_only" \
  -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON -DCMAKE_DISABLE_FIND_PACKAGE_GLPK=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_CLP=ON -DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=ON
echo "examples: plan_inventory (Bellman::planning alone)" >&2
"$work/planning_only/plan_inventory"
if readelf -d "$work/planning_only/plan_inventory" | grep NEEDED |
  grep -Ei 'ceres|glog|gflags|glpk|clp|coinutils'; then
  echo "examples: a program that links Bellman::planning alone needs the libraries above" >&2
  exit 1
fi
