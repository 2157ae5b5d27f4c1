#!/usr/bin/env bash
# The speed record: the Google Benchmarks (JSON out), the state -> command
# round trip over a private LCM bus, lockstep runs for the simulator's
# real-time factor, the same runs in one process against LCM processes, a
# realtime stand with the tools attached (scripts/realtime-with-tools.sh) and
# a coarse envelope at 1 and 2 jobs, then the summary in docs/performance.md
# (between its GENERATED markers) by scripts/benchmarks_summary.py. About 7
# minutes on an idle 2-core machine (twice that when it is loaded twice
# over); --quick for a try in about 3 minutes.
#
#   scripts/benchmarks.sh [--build DIR] [--out DIR] [--quick] [--no-doc]
#
# Needs a Release build (scripts/build.sh). valgrind (instruction counts)
# and GNU parallel (the sharded envelope) are used when installed, and the
# realtime stand needs root, tmux, Xvfb and lcm-spy (scripts/install-deps.sh
# installs them all); a step whose tools are missing says so and is skipped.
# Everything that opens an LCM socket runs in a private loopback-only network
# namespace: mbc run makes its own, roundtrip_benchmark enters one itself.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build
out=
quick=0
doc=1
while (($#)); do
  case $1 in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --out) out=$2; shift 2 ;;
    --quick) quick=1; shift ;;
    --no-doc) doc=0; shift ;;
    -h | --help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "benchmarks.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
out=${out:-$build/benchmark-results}
bench=$build/tests/benchmarks
mbc=$build/tools/mbc
for exe in "$bench"/{dynamics,tick,solvers,estimator,sim,roundtrip}_benchmark "$mbc" "$build/controller/mbc-controller"; do
  [[ -x $exe ]] || { echo "benchmarks.sh: $exe missing; build first (scripts/build.sh)" >&2; exit 2; }
done
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt")
[[ $build_type == Release ]] || echo "benchmarks.sh: warning: $build is a '$build_type' build, not Release" >&2

if ((quick)); then
  reps=2 min_time=0.05 roundtrip_s=5 env_dirs=4 env_tol=20 run_count=1 stand_s=10
else
  reps=5 min_time=0.2 roundtrip_s=60 env_dirs=4 env_tol=10 run_count=3 stand_s=40
fi
scenarios=$root/config/scenarios
rm -rf "$out"
mkdir -p "$out"
start=$(date +%s)
sections=13
n=0
# One line of progress per step, and its start/end load in sections.jsonl.
step() {
  n=$((n + 1))
  step_name=$1
  step_start=$(date +%s.%N)
  step_load=$(cut -d' ' -f1-3 /proc/loadavg)
  printf '[%2d/%d] %-44s (%3d s so far, load %s)\n' "$n" "$sections" "$1" $(($(date +%s) - start)) "$step_load"
}
done_step() {
  python3 - "$out/sections.jsonl" "$step_name" "$step_start" "$step_load" <<'EOF'
import json, sys, time
path, name, t0, load0 = sys.argv[1:5]
load1 = open("/proc/loadavg").read().split()[:3]
with open(path, "a") as f:
    f.write(json.dumps({"step": name, "seconds": round(time.time() - float(t0), 1),
                        "load_start": [float(x) for x in load0.split()],
                        "load_end": [float(x) for x in load1]}) + "\n")
EOF
}
gbench() {  # gbench NAME BINARY ARGS...: JSON to $out/NAME.json, console to NAME.txt
  local name=$1 exe=$2
  shift 2
  "$exe" "$@" --benchmark_out="$out/$name.json" --benchmark_out_format=json >"$out/$name.txt" 2>&1
}
timed() {  # timed FILE CMD...: CMD's exit code, wall and CPU time (its children's too) as JSON to FILE
  python3 -c 'import json, resource, subprocess, sys, time
t0 = time.monotonic()
rc = subprocess.call(sys.argv[2:])
wall = time.monotonic() - t0
ru = resource.getrusage(resource.RUSAGE_CHILDREN)
with open(sys.argv[1], "w") as f:
    json.dump({"rc": rc, "wall_s": wall, "cpu_s": ru.ru_utime + ru.ru_stime}, f)
sys.exit(rc)' "$@"
}

step "machine"
{
  echo "{"
  echo "\"lscpu\": $(lscpu -J 2>/dev/null || echo null),"
  echo "\"nproc\": $(nproc),"
  echo "\"kernel\": \"$(uname -sr)\","
  echo "\"mem_kib\": $(awk '/MemTotal/ {print $2}' /proc/meminfo),"
  echo "\"compiler\": \"$($(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt") --version | head -1)\","
  echo "\"cxx_flags\": \"$(sed -n 's/^CMAKE_CXX_FLAGS_RELEASE:[A-Z]*=//p' "$build/CMakeCache.txt")\","
  echo "\"build_type\": \"$build_type\","
  echo "\"commit\": \"$(git -C "$root" rev-parse --short HEAD)$(git -C "$root" diff --quiet HEAD -- . ':!docs/performance.md' || echo -dirty)\","
  echo "\"date\": \"$(date -u +%Y-%m-%dT%H:%MZ)\","
  echo "\"quick\": $quick"
  echo "}"
} >"$out/machine.json"
done_step

step "dynamics update (dynamics_benchmark)"
gbench dynamics "$bench/dynamics_benchmark" --benchmark_filter='BM_[A-Za-z]+$|Percentiles' \
  --benchmark_repetitions=$reps --benchmark_min_time=$min_time
done_step

step "dynamics instruction count (callgrind)"
if command -v valgrind >/dev/null; then
  valgrind --tool=callgrind --callgrind-out-file="$out/callgrind.out" \
    --toggle-collect='mbc::UpdateKinematics*' --toggle-collect='mbc::InverseDynamics*' \
    "$bench/dynamics_benchmark" --benchmark_filter='BM_FullUpdate/iterations' >/dev/null 2>"$out/callgrind.log"
  callgrind_annotate --inclusive=yes "$out/callgrind.out" >"$out/callgrind.txt" 2>/dev/null
else
  echo "  valgrind not installed: no instruction counts"
fi
done_step

step "controller tick and stages (tick_benchmark)"
gbench tick "$bench/tick_benchmark" --benchmark_filter='BM_Tick|BM_Stage' \
  --benchmark_repetitions=$reps --benchmark_min_time=$min_time
done_step

step "state estimator tick (estimator_benchmark)"
gbench estimator "$bench/estimator_benchmark" \
  --benchmark_repetitions=$reps --benchmark_min_time=$min_time
done_step

step "NNLS, bounded LSQ, CoP fit (solvers_benchmark)"
gbench solvers "$bench/solvers_benchmark" \
  --benchmark_filter='BM_Nnls|BM_BoundedLsq|BM_CopFit/feet:2/setting:(-1|11)$' \
  --benchmark_repetitions=$reps --benchmark_min_time=$min_time
done_step

step "lockstep runs with the controller (mbc run)"
for s in forward-push lateral-push-single-support; do
  for k in $(seq 1 $run_count); do
    rc=0
    "$mbc" run "$scenarios/$s.yaml" --out "$out/runs/$s-$k" --quiet >/dev/null 2>"$out/runs-$s-$k.log" || rc=$?
    ((rc <= 1)) || { echo "benchmarks.sh: mbc run $s failed (exit $rc), see $out/runs-$s-$k.log" >&2; exit 1; }
  done
done
done_step

step "in-process against LCM processes (mbc run)"
# The two ways alternating, so that a change of the machine's load hits both
# alike. Every run of a scenario must give the same command stream.
mkdir -p "$out/inprocess"
for k in $(seq 1 $run_count); do
  for s in forward-push moving-plates; do
    for way in lcm in-process; do
      args=()
      [[ $way == in-process ]] && args=(--in-process)
      d=$out/inprocess/$s-$way-$k
      rc=0
      timed "$d.time.json" "$mbc" run "$scenarios/$s.yaml" --out "$d" --quiet "${args[@]}" >/dev/null 2>"$d.log" || rc=$?
      ((rc <= 1)) || { echo "benchmarks.sh: mbc run $s ($way) failed (exit $rc), see $d.log" >&2; exit 1; }
    done
  done
done
python3 - "$out/inprocess" <<'EOF'
import collections, json, os, sys
d = sys.argv[1]
hashes = collections.defaultdict(lambda: collections.defaultdict(list))
for run in sorted(e for e in os.listdir(d) if os.path.isdir(os.path.join(d, e))):
    try:
        with open(os.path.join(d, run, "summary.json")) as f:
            s = json.load(f)
    except (OSError, ValueError):
        sys.exit(f"benchmarks.sh: {d}/{run}/summary.json missing or unreadable")
    hashes[s["scenario"]][s.get("command_stream_hash", "none")].append(run)
bad = {name: h for name, h in hashes.items() if len(h) != 1}
for name, h in bad.items():
    print(f"benchmarks.sh: {name}: the command streams of the runs DIFFER: " +
          "; ".join(f"{k} ({', '.join(runs)})" for k, runs in h.items()), file=sys.stderr)
sys.exit(1 if bad else 0)
EOF
done_step

step "simulator alone, in process (sim_benchmark)"
gbench sim "$bench/sim_benchmark" --benchmark_filter='BM_Standing/rk3/1e-3/(flat|pitched10)/'
done_step

step "round trip over LCM, SCHED_OTHER (${roundtrip_s} s)"
gbench roundtrip "$bench/roundtrip_benchmark" --roundtrip_seconds=$roundtrip_s \
  --roundtrip_states="$out/runs/forward-push-1/log.lcm"
done_step

step "round trip over LCM, SCHED_FIFO (${roundtrip_s} s)"
if chrt -f 1 true 2>/dev/null; then
  gbench roundtrip_realtime "$bench/roundtrip_benchmark" --roundtrip_seconds=$roundtrip_s \
    --roundtrip_states="$out/runs/forward-push-1/log.lcm" --roundtrip_realtime
else
  echo "  SCHED_FIFO refused here: skipped"
fi
done_step

step "realtime stand, tools attached (${stand_s} s)"
# realtime-with-tools.sh exits 1 when a target is missed: that is a result,
# graded in the summary, not a failure of this script.
missing=$(for t in tmux Xvfb lcm-spy; do command -v $t >/dev/null || printf ' %s' $t; done)
if [[ $(id -u) -ne 0 ]]; then
  echo "  not root (the tools join a named private bus): skipped" | tee "$out/realtime-with-tools.skipped"
elif [[ -n $missing ]]; then
  echo "  not installed:$missing: skipped" | tee "$out/realtime-with-tools.skipped"
else
  rc=0
  bash "$root/scripts/realtime-with-tools.sh" --build "$build" --seconds $stand_s \
    --out "$out/realtime-with-tools" >"$out/realtime-with-tools.txt" 2>&1 || rc=$?
  echo "$rc" >"$out/realtime-with-tools.rc"
  ((rc <= 1)) || { echo "benchmarks.sh: realtime-with-tools.sh failed (exit $rc), see $out/realtime-with-tools.txt" >&2; exit 1; }
fi
done_step

step "envelope: $env_dirs directions: --jobs 1, --jobs 2, 2 shards by GNU parallel (x2)"
envelope() {  # envelope NAME ROUND ARGS...: wall time to $out/envelope-NAME-ROUND.time
  local name=$1 round=$2
  shift 2
  local t0
  t0=$(date +%s.%N)
  "$mbc" envelope "$scenarios/forward-push.yaml" --directions $env_dirs --tolerance $env_tol \
    --max-impulse 40 --quiet "$@" >"$out/envelope-$name-$round.txt" 2>&1
  echo "$t0 $(date +%s.%N)" >"$out/envelope-$name-$round.time"
}
# Two rounds, the three ways alternating, so that a change of the machine's
# load hits all three alike; the summary takes each way's faster round.
for round in 1 2; do
  envelope jobs1 $round --jobs 1 --out "$out/envelope-jobs1-$round"
  envelope jobs2 $round --jobs 2 --out "$out/envelope-jobs2-$round"
  if command -v parallel >/dev/null; then
    t0=$(date +%s.%N)
    "$mbc" envelope "$scenarios/forward-push.yaml" --directions $env_dirs --tolerance $env_tol \
      --max-impulse 40 --quiet --jobs 1 --print-jobs 2 --out "$out/envelope-parallel-$round" |
      parallel --will-cite -j 2 >"$out/envelope-parallel-$round.txt" 2>&1
    "$mbc" envelope --merge "$out"/envelope-parallel-$round/shard-*/envelope.json \
      --out "$out/envelope-parallel-$round" >>"$out/envelope-parallel-$round.txt" 2>&1
    echo "$t0 $(date +%s.%N)" >"$out/envelope-parallel-$round.time"
  else
    echo "  GNU parallel not installed: no sharded envelope"
  fi
done
done_step

echo "benchmarks.sh: results in $out ($(($(date +%s) - start)) s)"
if ((doc)); then
  python3 "$root/scripts/benchmarks_summary.py" "$out" "$root/docs/performance.md"
else
  python3 "$root/scripts/benchmarks_summary.py" "$out" -
fi
