#!/usr/bin/env bash
# A realtime stand with the tools a user attaches to look at it
# (docs/performance.md, "Realtime with the tools attached"): one realtime
# `mbc run` on a private bus, then `mbc monitor --bus` in a terminal (tmux),
# `mbc spy --bus` (lcm-spy, Java) on a virtual display (Xvfb), a second
# recorder (`mbc record --bus`) and a push (`mbc push --bus`). Prints what
# the run's summary says and exits 0 when every target is met:
#   >= 99.9 % of states answered within their period (commands_on_time over
#   the simulator's steps), no hold expiry, simulator overruns <= 0.1 % of
#   its periods, the robot standing.
#   scripts/realtime-with-tools.sh [--seconds S (40)] [--out DIR (runs/realtime-with-tools)]
#                                  [--no-tools] [--no-rt-scheduling] [--no-build] [--build DIR]
# --no-tools runs the same stand alone (the reference); --no-rt-scheduling
# passes mbc run's flag (the loops at SCHED_OTHER); --build DIR takes mbc
# from that build tree instead of building build/. Needs root (a named
# private bus, which the tools join with --bus) and tmux, Xvfb and lcm-spy
# (scripts/install-deps.sh installs them). Not part of the test suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=40
out=$root/runs/realtime-with-tools
tools=1
build=1
build_dir=$root/build
run_args=()
while (($#)); do
  case $1 in
    --seconds) seconds=${2:?}; shift 2 ;;
    --out) out=${2:?}; shift 2 ;;
    --no-tools) tools=0; shift ;;
    --no-rt-scheduling) run_args+=(--no-rt-scheduling); shift ;;
    --no-build) build=0; shift ;;
    --build) build_dir=$(cd "${2:?}" && pwd); build=0; shift 2 ;;
    *)
      echo "usage: scripts/realtime-with-tools.sh [--seconds S] [--out DIR] [--no-tools] [--no-rt-scheduling] [--no-build] [--build DIR]" >&2
      exit 2
      ;;
  esac
done
if [[ $(id -u) -ne 0 ]]; then
  echo "realtime-with-tools: needs root (a named private bus for the tools to join)" >&2
  exit 2
fi
((build)) && bash "$root/scripts/build.sh"
mbc=$build_dir/tools/mbc
rm -rf "$out"
mkdir -p "$out"
cat >"$out/stand.yaml" <<YAML
# Written by scripts/realtime-with-tools.sh: standing on flat ground; the
# push comes over the bus from mbc push.
name: realtime-with-tools
duration_s: $seconds
clock: realtime
stance: double
control_period_s: 0.001
controller: {params: config/controller.yaml, strategy: linear_priority}
YAML

pids=()
tmux_socket=mbc-rt-$$
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  tmux -L "$tmux_socket" kill-server 2>/dev/null || true
}
trap cleanup EXIT

echo "realtime-with-tools: ${seconds} s realtime stand$( ((tools)) && echo ", with monitor, lcm-spy, a second recorder and a push"), output in $out"
"$mbc" run "$out/stand.yaml" --out "$out" --realtime --quiet "${run_args[@]}" >"$out/run.out" 2>"$out/run.err" &
run_pid=$!
pids+=("$run_pid")
bus=""
for _ in $(seq 1 300); do
  kill -0 "$run_pid" 2>/dev/null || break
  bus=$(sed -n 's/^mbc run: private bus \([^;]*\);.*/\1/p' "$out/run.err" | head -1)
  [[ -n $bus ]] && break
  sleep 0.1
done
if [[ -z $bus ]]; then
  echo "realtime-with-tools: the run did not start:" >&2
  cat "$out/run.err" >&2
  exit 1
fi
sed -n 's/^mbc run: simulator and controller loops: /realtime-with-tools: loops: /p' "$out/run.err"

if ((tools)); then
  # The monitor in a terminal, refreshing at its default rate.
  tmux -L "$tmux_socket" new-session -d -s monitor -x 160 -y 50 "$mbc monitor --bus $bus"
  # lcm-spy on a virtual display.
  display=""
  for d in $(seq 90 120); do
    [[ -e /tmp/.X11-unix/X$d || -e /tmp/.X$d-lock ]] && continue
    display=:$d
    break
  done
  Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp >"$out/xvfb.log" 2>&1 &
  pids+=("$!")
  sleep 1
  DISPLAY=$display "$mbc" spy --bus "$bus" >"$out/spy.log" 2>&1 &
  pids+=("$!")
  # A second recorder of the whole bus.
  "$mbc" record --bus "$bus" "$out/second.lcm" --duration "$((seconds + 5))" --quiet >"$out/second-record.log" 2>&1 &
  pids+=("$!")
  # A push a quarter of the way in (the JVM has started by then).
  sleep "$((seconds / 4))"
  "$mbc" push --bus "$bus" --force 60,0,0 --duration 0.1 >"$out/push.log" 2>&1 ||
    echo "realtime-with-tools: the push was not accepted (see $out/push.log)" >&2
fi

rc=0
wait "$run_pid" || rc=$?
cleanup
trap - EXIT

python3 - "$out" "$rc" <<'PY'
import json, os, sys
out, rc = sys.argv[1], int(sys.argv[2])
def load(name):
    try:
        with open(os.path.join(out, name)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}
summary, sim, ctl = load("summary.json"), load("sim_summary.json"), load("controller_summary.json")
steps = max(sim.get("steps", 0), 1)
ok = True
def line(name, value, good=None):
    global ok
    if good is not None:
        ok = ok and good
    mark = "" if good is None else ("  [ok]" if good else "  [FAIL]")
    print(f"realtime-with-tools: {name:<26} {value}{mark}")
on_time = sim.get("commands_on_time", 0)
line("robot", f"{'standing' if summary.get('survived') else 'FELL'} (mbc run exit {rc}), "
     f"max CoM error {summary.get('max_com_error_m', float('nan')):.4f} m", bool(summary.get("survived")))
line("states answered in time", f"{on_time} of {steps} ({100.0 * on_time / steps:.2f} %; target >= 99.9 %)",
     on_time >= 0.999 * steps)
line("hold expiries", f"{sim.get('hold_expired_steps', -1)} steps (target 0)", sim.get("hold_expired_steps", -1) == 0)
ovr = sim.get("realtime_overruns", -1)
line("simulator overruns", f"{ovr} of {steps} periods ({100.0 * ovr / steps:.2f} %; target <= 0.1 %)",
     0 <= ovr <= 0.001 * steps)
lat = summary.get("command_latency_us", {})
line("state-to-command latency", f"p50 {lat.get('p50', 0):.0f} us, p99 {lat.get('p99', 0):.0f} us, max {lat.get('max', 0):.0f} us")
step = sim.get("step_us", {})
line("simulator step", f"p50 {step.get('p50', 0):.0f} us, p99 {step.get('p99', 0):.0f} us, max {step.get('max', 0):.0f} us")
tick = summary.get("tick_us", {})
line("controller tick", f"p50 {tick.get('p50', 0):.0f} us, p99 {tick.get('p99', 0):.0f} us, max {tick.get('max', 0):.0f} us; "
     f"deadline misses {summary.get('deadline_misses', -1)}, late commands {summary.get('commands_late', -1)}")
sys.exit(0 if ok else 1)
PY
