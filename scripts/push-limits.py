#!/usr/bin/env python3
"""What limits a push near the envelope's edge (docs/results.md, "What limits
the forward push").

Runs, for each impulse of a list, the trial `mbc envelope` runs: double
support on flat, still ground (mu 0.8, shipped parameters, as
config/scenarios/forward-push.yaml), one push of that impulse over 0.1 s at
1 s on the trunk's CoM, lockstep, in-process, until 3 s after the push. Then
it reads each run's log (`mbc plot` for the controller status, the simulator
truth and the soles' frames; `mbc export` for commands and states) and prints
one table row per impulse, over the window from the push's start to
`--window` seconds after its end:

- survived, and why not (summary.json);
- the trunk's largest forward pitch;
- each foot's slip at the window's end and its ticks at the friction limit
  (|f_t| / f_n >= 0.99 mu, simulator truth, loaded feet);
- ticks with the controller's CoP within 1 mm of a sole's toe edge (each
  foot), and when the first came;
- ticks with the controller's torque-clamped flag, and per joint the ticks
  whose command sits at the URDF effort limit;
- ticks where the controller's plan puts more than 95 % of the vertical load
  on one foot, and how often that foot changes.

usage: push-limits.py --out DIR [--impulses 16.5:20:0.25] [--direction-deg 0] [--window 0.7]
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MBC = os.path.join(ROOT, "build", "tools", "mbc")
URDF = os.path.join(ROOT, "models", "biped.urdf")
MU = 0.8
PUSH_START_S = 1.0
PUSH_DURATION_S = 0.1

SCENARIO = """name: push-limits
duration_s: {duration}
clock: lockstep
stance: double
control_period_s: 0.001
plates:
  left: {{roll_deg: 0, pitch_deg: 0, friction: {mu}}}
  right: {{roll_deg: 0, pitch_deg: 0, friction: {mu}}}
pushes:
  - {{start_s: {start}, duration_s: {length}, force_n: [{fx!r}, {fy!r}, 0], body: torso}}
controller: {{params: config/controller.yaml, strategy: linear_priority}}
"""


def read_csv(path):
    """{column: list of floats} of an `mbc export` CSV."""
    with open(path) as f:
        rows = csv.reader(f)
        head = next(rows)
        cols = [[] for _ in head]
        for row in rows:
            for i, v in enumerate(row):
                cols[i].append(float(v))
    return dict(zip(head, cols))


def mbc(*args):
    return subprocess.run([MBC, *args], check=True, capture_output=True, text=True).stdout


def efforts():
    """Effort limits [N m] of the driven joints in model order."""
    names = json.loads(mbc("inspect", "model"))["joint_names"]
    limits = {}
    for joint in ET.parse(URDF).getroot().iter("joint"):
        limit = joint.find("limit")
        if limit is not None and "effort" in limit.attrib:
            limits[joint.get("name")] = float(limit.get("effort"))
    return names, [limits[n] for n in names]


def in_window(times, end):
    return [i for i, t in enumerate(times) if PUSH_START_S <= t < end]


def analyse(run, end, names, limits, half_length):
    summary = json.load(open(os.path.join(run, "summary.json")))
    mbc("plot", run, "--out", os.path.join(run, "plots"))
    mbc("export", os.path.join(run, "log.lcm"), "--csv", os.path.join(run, "csv"), "--channels",
        "MBC_COMMAND|MBC_STATE")
    truth = read_csv(os.path.join(run, "plots", "csv", "MBC_SIM_TRUTH.csv"))
    status = read_csv(os.path.join(run, "plots", "csv", "MBC_CONTROLLER_STATUS.csv"))
    soles = read_csv(os.path.join(run, "plots", "csv", "sole_frames.csv"))
    command = read_csv(os.path.join(run, "csv", "MBC_COMMAND.csv"))
    state = read_csv(os.path.join(run, "csv", "MBC_STATE.csv"))
    row = {"survived": summary["survived"], "fall_reason": summary["fall_reason"]}

    t = [u * 1e-6 for u in state["utime"]]
    pitch = []
    for i in in_window(t, end):
        w, x, y, z = (state["q_%d" % k][i] for k in (3, 4, 5, 6))
        pitch.append(math.degrees(math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))))
    row["trunk_pitch_max_deg"] = max(pitch)

    t = [u * 1e-6 for u in truth["utime"]]
    window = in_window(t, end)
    row["slip_mm"], row["friction_limit_ticks"] = [], []
    for foot in (0, 1):
        f = [[truth["foot_wrench_%d_%d" % (foot, k)][i] for k in (3, 4, 5)] for i in window]
        row["friction_limit_ticks"].append(
            sum(1 for fx, fy, fz in f if fz > 1 and math.hypot(fx, fy) >= 0.99 * MU * fz))
        row["slip_mm"].append(1000 * truth["foot_slip_%d" % foot][window[-1]])

    # The controller's CoP in each sole's frame (the soles' frames by time stamp).
    sole_index = {u: i for i, u in enumerate(soles["utime"])}
    t = [u * 1e-6 for u in status["utime"]]
    window = in_window(t, end)
    row["cop_on_toe_ticks"], row["one_foot_plan_ticks"], row["cop_on_toe_from_s"] = [], 0, None
    for foot, side in ((0, "l"), (1, "r")):
        n = 0
        for i in window:
            j = sole_index.get(status["utime"][i])
            if j is None:
                continue
            d = [status["foot_cop_%d_%d" % (foot, k)][i] - soles["%s_p_%d" % (side, k)][j]
                 for k in range(3)]
            x = sum(soles["%s_R_%d" % (side, 3 * k)][j] * d[k] for k in range(3))  # R^T d, x
            if x >= half_length - 1e-3:
                n += 1
                if row["cop_on_toe_from_s"] is None or t[i] < row["cop_on_toe_from_s"]:
                    row["cop_on_toe_from_s"] = t[i]
        row["cop_on_toe_ticks"].append(n)
    loaded = []  # the foot carrying > 95 % of the plan's vertical load, tick by tick
    for i in window:
        fz = (status["foot_force_0_2"][i], status["foot_force_1_2"][i])
        if min(fz) < 0.05 * sum(fz):
            loaded.append(0 if fz[0] > fz[1] else 1)
    row["one_foot_plan_ticks"] = len(loaded)
    row["one_foot_plan_changes"] = sum(1 for a, b in zip(loaded, loaded[1:]) if a != b)
    row["clamped_ticks"] = sum(1 for i in window if int(status["fault_flags"][i]) & 16)

    t = [u * 1e-6 for u in command["utime"]]
    window = in_window(t, end)
    row["at_effort_limit_ticks"] = {}
    for k, (name, limit) in enumerate(zip(names, limits)):
        n = sum(1 for i in window if abs(command["tau_%d" % k][i]) >= limit - 1e-6)
        if n:
            row["at_effort_limit_ticks"][name] = n
    row["window_ticks"] = len(window)
    return row


def impulses(text):
    lo, hi, step = (float(v) for v in text.split(":"))
    n = int(round((hi - lo) / step))
    return [round(lo + k * step, 10) for k in range(n + 1)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="runs/push-limits")
    ap.add_argument("--impulses", default="16.5:20:0.25", help="FIRST:LAST:STEP [N s]")
    ap.add_argument("--direction-deg", type=float, default=0.0)
    ap.add_argument("--window", type=float, default=0.7, help="seconds after the push's end")
    args = ap.parse_args()
    if not os.access(MBC, os.X_OK):
        print("push-limits: build mbc first (%s)" % MBC, file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    names, limits = efforts()
    half_length = json.loads(mbc("inspect", "model"))["feet"]["left"]["sole_size"][0] / 2
    end = PUSH_START_S + PUSH_DURATION_S + args.window
    print("| impulse [N s] | survived | trunk pitch max [deg] | slip L/R [mm] | ticks at mu L/R "
          "| CoP on the toe L/R (from) | torque clamped | at the effort limit | plan on one foot (changes) |")
    print("|---|---|---|---|---|---|---|---|---|")
    results = []
    for j in impulses(args.impulses):
        f = j / PUSH_DURATION_S
        a = math.radians(args.direction_deg)
        run = os.path.join(args.out, "j%.3f" % j)
        yaml = run + ".yaml"
        with open(yaml, "w") as out:
            out.write(SCENARIO.format(duration=PUSH_START_S + 3, mu=MU, start=PUSH_START_S,
                                      length=PUSH_DURATION_S, fx=f * math.cos(a), fy=f * math.sin(a)))
        with open(run + ".log", "w") as log:
            rc = subprocess.run([MBC, "run", yaml, "--in-process", "--quiet", "--out", run], cwd=ROOT,
                                stdout=log, stderr=subprocess.STDOUT).returncode
        if rc not in (0, 1):
            print("push-limits: %s: mbc run exited %d" % (yaml, rc), file=sys.stderr)
            return 1
        r = analyse(run, end, names, limits, half_length)
        r["impulse_ns"] = j
        results.append(r)
        limited = ", ".join("%s %d" % kv for kv in r["at_effort_limit_ticks"].items()) or "-"
        toe_from = r["cop_on_toe_from_s"]
        print("| %.2f | %s | %.1f | %.1f / %.1f | %d / %d | %d / %d (%s) | %d | %s | %d (%d) |" % (
            j, "yes" if r["survived"] else "no (%s)" % r["fall_reason"], r["trunk_pitch_max_deg"],
            r["slip_mm"][0], r["slip_mm"][1], r["friction_limit_ticks"][0], r["friction_limit_ticks"][1],
            r["cop_on_toe_ticks"][0], r["cop_on_toe_ticks"][1],
            "-" if toe_from is None else "%.3f s" % toe_from, r["clamped_ticks"], limited,
            r["one_foot_plan_ticks"], r["one_foot_plan_changes"]), flush=True)
    print("of %d ticks from the push's start to %.1f s after its end" % (results[-1]["window_ticks"], args.window))
    with open(os.path.join(args.out, "push-limits.json"), "w") as out:
        json.dump(results, out, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
