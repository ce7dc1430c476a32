#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang, ASan and UBSan in
# ${BELLMAN_FUZZ_BUILD_DIR:-build-fuzz} and runs each for SECONDS (default 30),
# or only the TARGETs named (lake_map mdp_json gym_json policy cli lp).
#   scripts/fuzz.sh                 # 30 s each
#   scripts/fuzz.sh 3600 mdp_json   # an hour on the JSON MDP reader
# Each target starts from its seeds in fuzz/corpus/TARGET and keeps what it
# learns in BUILD/corpus/TARGET, so a second run goes on where the first
# stopped; the repository's seeds are never rewritten. A crash, a leak, a
# sanitizer report, an input slower than 10 s or above 2 GB fails the script
# and leaves the input in BUILD/artifacts/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BELLMAN_FUZZ_BUILD_DIR:-$root/build-fuzz}
seconds=${1:-30}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=(lake_map mdp_json gym_json policy cli lp cassandra csv csr_arrays binary); fi

fuzzers=()
for target in "${targets[@]}"; do fuzzers+=("${target}_fuzzer"); done
if [ "${BELLMAN_FUZZ_BUILT:-0}" = 1 ]; then
  # scripts/test.sh built them beside the sanitized tests, in that folder.
  cmake --build "$build_dir" --parallel "$(nproc)" $(printf -- '--target %s ' "${fuzzers[@]}")
else
  BELLMAN_BUILD_DIR=$build_dir BELLMAN_CMAKE_ARGS="-DCMAKE_CXX_COMPILER=clang++ \
    -DBELLMAN_FUZZ=ON -DBELLMAN_BUILD_TESTS=OFF -DBELLMAN_BUILD_BENCHMARKS=OFF" \
    "$root/scripts/build.sh" "${fuzzers[@]}"
fi

declare -A dictionary=([lake_map]=lake_map [mdp_json]=json [gym_json]=json
                       [policy]=json [cli]=cli [lp]=lp [cassandra]=cassandra [csv]=csv
                       [csr_arrays]=csr_arrays [binary]=binary)
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp"
mkdir -p "$build_dir/artifacts"
for target in "${targets[@]}"; do
  corpus=$build_dir/corpus/$target
  log=$build_dir/fuzz-$target.log
  mkdir -p "$corpus"
  if ! "$build_dir/fuzz/${target}_fuzzer" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 \
      -dict="$root/fuzz/${dictionary[$target]}.dict" \
      -artifact_prefix="$build_dir/artifacts/$target-" \
      "$corpus" "$root/fuzz/corpus/$target" >"$log" 2>&1; then
    tail -n 60 "$log" >&2
    echo "fuzz: $target FAILED; the input is in $build_dir/artifacts/ (log: $log)" >&2
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  cover=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1)
  echo "fuzz: $target: $runs inputs in $seconds s ($rate/s), $cover, no failure" >&2
done
