#!/usr/bin/env python3
"""Runs every shipped scenario with `mbc run` (and the forward push once more
with --realtime) and prints the table of docs/running.md: survived, CoM error,
CoP margin, slip, settling after the push, tick times, deadline misses, wall
time and real-time factor, from each run's summary.json.

usage: scenario-table.py [--out DIR]
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MBC = os.path.join(ROOT, "build", "tools", "mbc")
RUNS = [
    ("forward-push", []),
    ("forward-push", ["--realtime"]),
    ("lateral-push-single-support", []),
    ("moving-plates", []),
    ("no-control-falls", []),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="runs/table")
    args = ap.parse_args()
    if not os.access(MBC, os.X_OK):
        print("scenario-table: build first (scripts/build.sh)", file=sys.stderr)
        return 2
    print("| scenario | clock | survived | max / final CoM error | min CoP margin | slip | "
          "push: peak error, below 1 cm after | tick p50 / p99 / max | deadline misses | wall time | RTF |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, extra in RUNS:
        clock = "realtime" if "--realtime" in extra else "lockstep"
        out = os.path.join(args.out, name + ("-realtime" if extra else ""))
        print(f"scenario-table: {name} ({clock})", file=sys.stderr, flush=True)
        subprocess.run([MBC, "run", os.path.join(ROOT, "config", "scenarios", name + ".yaml"),
                        "--out", out, "--quiet"] + extra, stdout=subprocess.DEVNULL)
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        survived = "yes" if s["survived"] else f"no: {s['fall_reason']}"
        pushes = "; ".join(f"{1000 * p['peak_com_error_m']:.1f} mm, {p['settle_time_s']:.2f} s"
                           + ("" if p["settled"] else " (not settled)") for p in s.get("pushes", [])) or "-"
        t = s["tick_us"]
        rtf = s["sim_time_s"] / s["wall_time_s"] if s["wall_time_s"] > 0 else float("nan")
        print(f"| {name} | {clock} | {survived} | {1000 * s['max_com_error_m']:.1f} / "
              f"{1000 * s['final_com_error_m']:.1f} mm | {1000 * s['min_cop_margin_m']:.1f} mm | "
              f"{1000 * s['max_foot_slip_m']:.1f} mm | {pushes} | {t['p50']:.0f} / {t['p99']:.0f} / "
              f"{t['max']:.0f} µs | {s['deadline_misses']} | {s['wall_time_s']:.1f} s | {rtf:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
