#!/usr/bin/env bash
# Soak run (docs/reliability.md, Soak): one realtime `mbc run` of a long
# scenario on a private bus, pushed every few seconds by `mbc push` with a
# random horizontal force well below the survivable limit (seeded), while the
# resident memory of mbc-sim and mbc-controller is sampled. Prints crashes,
# memory over time, deadline misses and logger losses (mbc record --check),
# and exits 0 when every figure is within its bound:
#   no crash and the robot standing; each process's resident memory within
#   1 MiB after the warm-up; controller deadline misses < 0.1 % of its
#   periods; every state, truth and command message that was sent in the log
#   (and no gap in the state sequence, mbc record --check).
#   scripts/soak.sh [--minutes M (30)] [--seed S (1)] [--out DIR (runs/soak)]
#                   [--max-force N (60)] [--rt-priority P] [--no-build]
# --rt-priority P runs both processes' loops at SCHED_FIFO priority P
# (mbc run --rt-priority; needs root or CAP_SYS_NICE).
# Not part of the test suite (30 minutes by default).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
minutes=30
seed=1
out=$root/runs/soak
max_force=60
rt_args=()
build=1
while (($#)); do
  case $1 in
    --minutes) minutes=${2:?}; shift 2 ;;
    --seed) seed=${2:?}; shift 2 ;;
    --out) out=${2:?}; shift 2 ;;
    --max-force) max_force=${2:?}; shift 2 ;;
    --rt-priority) rt_args=(--rt-priority "${2:?}"); shift 2 ;;
    --no-build) build=0; shift ;;
    *) echo "usage: scripts/soak.sh [--minutes M] [--seed S] [--out DIR] [--max-force N] [--rt-priority P] [--no-build]" >&2; exit 2 ;;
  esac
done
((build)) && bash "$root/scripts/build.sh"
mbc=$root/build/tools/mbc
duration_s=$((minutes * 60))
# Memory is compared after the warm-up: a quarter of the run, at most 2 min.
warmup_s=$((duration_s / 4 < 120 ? duration_s / 4 : 120))
rm -rf "$out"
mkdir -p "$out"
cat >"$out/soak.yaml" <<YAML
# Written by scripts/soak.sh: standing on flat ground; the pushes come over
# the bus from mbc push.
name: soak
duration_s: $duration_s
clock: realtime
stance: double
control_period_s: 0.001
controller: {params: config/controller.yaml, strategy: linear_priority}
YAML

echo "soak: $minutes min realtime${rt_args:+ at SCHED_FIFO ${rt_args[1]}}, seed $seed, pushes up to $max_force N for 0.1 s every 3-6 s, output in $out"
"$mbc" run "$out/soak.yaml" --out "$out" --realtime "${rt_args[@]}" --quiet >"$out/run.out" 2>"$out/run.err" &
run_pid=$!
trap 'kill "$run_pid" 2>/dev/null || true' EXIT

# The bus name, then the two processes (children of mbc run).
bus=""
sim_pid=""
ctl_pid=""
for _ in $(seq 1 300); do
  kill -0 "$run_pid" 2>/dev/null || break
  [[ -z $bus ]] && bus=$(sed -n 's/^mbc run: private bus \([^;]*\);.*/\1/p' "$out/run.err" | head -1)
  while read -r pid comm; do
    [[ $comm == mbc-sim ]] && sim_pid=$pid
    [[ $comm == mbc-controller ]] && ctl_pid=$pid
  done < <(ps -o pid=,comm= --ppid "$run_pid" 2>/dev/null || true)
  [[ -n $bus && -n $sim_pid && -n $ctl_pid ]] && break
  sleep 0.1
done
if [[ -z $bus || -z $sim_pid || -z $ctl_pid ]]; then
  echo "soak: the run did not start (bus '$bus', mbc-sim '$sim_pid', mbc-controller '$ctl_pid'):" >&2
  cat "$out/run.err" >&2
  exit 1
fi
echo "soak: bus $bus, mbc-sim pid $sim_pid, mbc-controller pid $ctl_pid"

rss_kib() { awk '/^VmRSS:/ { print $2 }' "/proc/$1/status" 2>/dev/null || true; }

RANDOM=$seed
echo "t_s,sim_rss_kib,controller_rss_kib" >"$out/rss.csv"
echo "t_s,fx_n,fy_n,duration_s,status" >"$out/pushes.csv"
start=$(date +%s.%N)
next_sample=0
next_push=$((3 + RANDOM % 4))
pushes=0
pushes_failed=0
while kill -0 "$run_pid" 2>/dev/null; do
  now=$(awk -v s="$start" -v n="$(date +%s.%N)" 'BEGIN { printf "%d", n - s }')
  if ((now >= next_sample)); then
    s=$(rss_kib "$sim_pid")
    c=$(rss_kib "$ctl_pid")
    [[ -n $s && -n $c ]] && echo "$now,$s,$c" >>"$out/rss.csv"
    next_sample=$((now + 10))
  fi
  # Stop pushing 5 s before the end, so that the last push has settled.
  if ((now >= next_push && now < duration_s - 5)); then
    angle=$((RANDOM % 360))
    force=$((max_force / 3 + RANDOM % (max_force - max_force / 3 + 1)))
    read -r fx fy < <(awk -v a="$angle" -v f="$force" 'BEGIN { r = a * 3.14159265358979 / 180; printf "%.1f %.1f\n", f * cos(r), f * sin(r) }')
    status=accepted
    if ! "$mbc" push --bus "$bus" --force "$fx,$fy,0" --duration 0.1 >>"$out/push.log" 2>&1; then
      status=failed
      pushes_failed=$((pushes_failed + 1))
    fi
    pushes=$((pushes + 1))
    echo "$now,$fx,$fy,0.1,$status" >>"$out/pushes.csv"
    next_push=$((now + 3 + RANDOM % 4))
  fi
  sleep 0.5
done
rc=0
wait "$run_pid" || rc=$?
trap - EXIT

check=0
"$mbc" record --check "$out/log.lcm" >"$out/record-check.txt" 2>&1 || check=$?

python3 - "$out" "$rc" "$check" "$warmup_s" "$pushes" "$pushes_failed" <<'PY'
import csv, json, os, sys
out, rc, check, warmup, pushes, pushes_failed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6])
def load(name):
    try:
        with open(os.path.join(out, name)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}
summary, sim, ctl = load("summary.json"), load("sim_summary.json"), load("controller_summary.json")
ok = True
def line(name, value, good):
    global ok
    ok = ok and good
    print(f"soak: {name:<22} {value}  [{'ok' if good else 'FAIL'}]")

crash = rc not in (0, 1) or sim.get("exit_reason") != "completed" or not ctl
line("crashes", f"mbc run exit {rc}, simulator: {sim.get('exit_reason')}, controller summary: {'written' if ctl else 'missing'}", not crash)
line("robot", f"{'survived' if summary.get('survived') else 'FELL'} ({summary.get('fall_reason')}), "
     f"{summary.get('sim_time_s', 0):.1f} s simulated, max CoM error {summary.get('max_com_error_m', float('nan')):.3f} m", bool(summary.get("survived")))
line("pushes", f"{pushes} sent, {pushes_failed} not accepted; simulator accepted {sim.get('pushes_accepted')}", pushes_failed == 0)

rows = list(csv.DictReader(open(os.path.join(out, "rss.csv"))))
for key, label in (("sim_rss_kib", "mbc-sim"), ("controller_rss_kib", "mbc-controller")):
    all_v = [(int(r["t_s"]), int(r[key])) for r in rows]
    after = [v for t, v in all_v if t >= warmup]
    if not after:
        line(f"memory {label}", "no samples after the warm-up", False)
        continue
    spread = max(after) - min(after)
    series = " ".join(f"{t}s:{v / 1024:.1f}" for t, v in all_v[:: max(1, len(all_v) // 12)])
    line(f"memory {label}", f"{min(after) / 1024:.2f}..{max(after) / 1024:.2f} MiB after {warmup} s "
         f"(spread {spread} KiB, {len(after)} samples); MiB over time: {series}", spread <= 1024)

# The controller's wall clock runs 1000 periods a second; a miss is a period
# whose tick did not run on time.
periods = int(round(1000 * sim.get("wall_time_s", 0)))
misses = ctl.get("deadline_misses", summary.get("deadline_misses", 0))
frac = misses / periods if periods else 1.0
line("deadline misses", f"{misses} of {periods} controller periods ({100 * frac:.4f} %); ticks {ctl.get('ticks')}, "
     f"safe-mode entries {ctl.get('safe_mode_entries')}, tick p50/p99/max {ctl.get('tick_us', {}).get('p50')}/"
     f"{ctl.get('tick_us', {}).get('p99')}/{ctl.get('tick_us', {}).get('max')} us; simulator overruns "
     f"{sim.get('realtime_overruns')}, hold expired {sim.get('hold_expired_steps')} steps", periods > 0 and frac < 0.001)
# Logger losses: every message the processes sent is in the log. (In the wall
# clock the controller answers the newest state, so MBC_COMMAND's sequence
# numbers have gaps that are not losses; record --check lists them.)
logged = summary.get("log", {}).get("messages", {})
lost_states = sim.get("steps", 0) + 1 - logged.get("MBC_STATE", 0)
lost_truth = sim.get("steps", 0) + 1 - logged.get("MBC_SIM_TRUTH", 0)
lost_commands = ctl.get("commands_sent", 0) - logged.get("MBC_COMMAND", 0)
report = open(os.path.join(out, "record-check.txt")).read().strip().splitlines()
state_line = next((l for l in report if l.startswith("MBC_STATE")), "MBC_STATE ?")
line("logger losses", f"MBC_STATE {lost_states}, MBC_SIM_TRUTH {lost_truth}, MBC_COMMAND {lost_commands} "
     f"(of {sim.get('steps', 0) + 1}, {sim.get('steps', 0) + 1}, {ctl.get('commands_sent', 0)} sent); "
     f"record --check: {' '.join(state_line.split())}",
     lost_states == 0 and lost_truth == 0 and lost_commands == 0 and " 0 gaps" in state_line)
# Not a bound of the soak, but what a long run shows first: the feet's
# slide on the ground, which the pushes add up (docs/reliability.md, Soak).
print(f"soak: {'foot slip':<22} largest {1000 * summary.get('max_foot_slip_m', float('nan')):.1f} mm "
      f"(reported, not bounded); final CoM error {1000 * summary.get('final_com_error_m', float('nan')):.1f} mm")
print("soak: PASSED" if ok else "soak: FAILED")
sys.exit(0 if ok else 1)
PY
