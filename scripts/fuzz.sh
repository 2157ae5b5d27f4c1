#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang-14, AddressSanitizer and
# UndefinedBehaviorSanitizer) into build-fuzz/ and runs them from the seed
# corpus (docs/reliability.md, Fuzzing).
#   scripts/fuzz.sh TARGET|all [--time S] [--runs N] [--jobs J]
# --time S: run each target for S seconds (default 15); --runs N: stop each
# after N executions instead (no time limit). New inputs go to
# build-fuzz/fuzz-corpus/TARGET, crashing inputs to build-fuzz/fuzz-artifacts/.
# Prints one line per target with the executions; exits 1 when any target
# crashed, leaked or drew a sanitizer report.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
all_targets=(state command scenario push_script urdf robot_file tick sensors estimator)

usage() {
  echo "usage: scripts/fuzz.sh TARGET|all [--time S] [--runs N] [--jobs J]" >&2
  echo "targets: ${all_targets[*]}" >&2
  exit 2
}

(($# >= 1)) || usage
which=$1
shift
time_s=15
runs=""
jobs=2
while (($#)); do
  case $1 in
    --time) time_s=${2:?}; shift 2 ;;
    --runs) runs=${2:?}; shift 2 ;;
    --jobs) jobs=${2:?}; shift 2 ;;
    *) usage ;;
  esac
done
if [[ $which == all ]]; then
  targets=("${all_targets[@]}")
else
  [[ " ${all_targets[*]} " == *" $which "* ]] || usage
  targets=("$which")
fi

bash "$root/scripts/install-deps.sh"
build=$root/build-fuzz
if [[ ! -f $build/CMakeCache.txt ]]; then
  # -O1 and line tables only (-g1): symbolised reports, a shorter build.
  CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DMBC_FUZZ=ON >/dev/null
fi
cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=()
for t in "${targets[@]}"; do
  work=$build/fuzz-corpus/$t
  artifacts=$build/fuzz-artifacts
  mkdir -p "$work" "$artifacts"
  log=$build/fuzz-$t.log
  args=(-print_final_stats=1 -artifact_prefix="$artifacts/$t-")
  if [[ -n $runs ]]; then
    args+=(-runs="$runs")
  else
    args+=(-max_total_time="$time_s")
  fi
  dict=$root/tests/fuzz/$t.dict
  [[ -f $dict ]] && args+=(-dict="$dict")
  start=$(date +%s)
  if "$build/tests/fuzz/fuzz_$t" "${args[@]}" "$work" "$root/tests/fuzz/corpus/$t" >"$log" 2>&1; then
    status=ok
  else
    status=FAILED
    failed+=("$t")
  fi
  secs=$(($(date +%s) - start))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  echo "fuzz $t: ${execs:-?} executions in ${secs} s (${rate:-?}/s), $status (log: ${log#"$root"/})"
  if [[ $status == FAILED ]]; then
    grep -E "ERROR|SUMMARY|contract broken|runtime error|Test unit written" "$log" | head -20 >&2 || true
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: failed: ${failed[*]}" >&2
  exit 1
fi
