#!/usr/bin/env python3
"""Coordinate search over controller parameters with the push envelope as the
objective (docs/results.md, "Tuning").

Each candidate parameter file is config/controller.yaml with some keys
replaced (config/controller-paper.yaml is evaluated too, for reference); each evaluation is `mbc envelope` over the objective's directions
(lockstep runs, in-process, so the search is reproducible: same start, same
steps, same numbers). The objective is the smallest ratio impulse / target over the
stances: forward in double support (target 20 N s) and leftward on the left
foot (target 12 N s). Prints each evaluation and writes OUT/tuning.json.

usage: tune-envelope.py [--out DIR] [--tolerance NS] [--rounds N]
"""
import argparse
import copy
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MBC = os.path.join(ROOT, "build", "tools", "mbc")
BASE_PARAMS = os.path.join(ROOT, "config", "controller.yaml")

# (stance scenario, push direction [deg], target [N s])
OBJECTIVES = [
    ("forward-push.yaml", 0.0, 20.0),
    ("lateral-push-single-support.yaml", 90.0, 12.0),
]

# Each knob: a YAML key path and the values tried, the shipped value first.
# The horizontal CoM gains are not searched here: they were chosen so that a
# push's CoM error settles below 1 cm within 3 s (docs/controller.md).
KNOBS = [
    ("strategy", ["0.0", "0.25", "0.5"]),
    ("momentum.gamma21", ["[20, 20, 20]", "[10, 10, 10]", "[40, 40, 40]"]),
    ("joint_accelerations.w", ["0.97", "0.9", "0.99"]),
]


def params_text(settings):
    """config/controller.yaml with the given 'section.key' -> value settings."""
    lines = open(BASE_PARAMS).read().splitlines()
    section = None
    out = []
    for line in lines:
        m = re.match(r"^([a-z_]+):\s*(.*)$", line)
        if m:
            section = m.group(1)
            key = m.group(1)
            if key in settings:
                line = f"{key}: {settings[key]}"
        else:
            m = re.match(r"^(\s+)([a-z_0-9]+):\s*([^#]*?)(\s*#.*)?$", line)
            if m and section and f"{section}.{m.group(2)}" in settings:
                line = f"{m.group(1)}{m.group(2)}: {settings[section + '.' + m.group(2)]}{m.group(4) or ''}"
        out.append(line)
    return "\n".join(out) + "\n"


def evaluate(settings, out_dir, tolerance, cache, params=None):
    key = json.dumps(settings, sort_keys=True) + (params or "")
    if key in cache:
        return cache[key]
    tag = f"eval_{len(cache)}"
    if params is None:
        params = os.path.join(out_dir, tag + ".yaml")
        with open(params, "w") as f:
            f.write(params_text(settings))
    ratios, impulses = [], []
    for scenario, angle, target in OBJECTIVES:
        env_dir = os.path.join(out_dir, tag, scenario.replace(".yaml", ""))
        # One direction at the given angle: --directions N puts direction k at
        # 360 k / N, so 4 directions give 0 and 90 deg; only the one needed is read.
        subprocess.run([MBC, "envelope", os.path.join(ROOT, "config", "scenarios", scenario),
                        "--out", env_dir, "--directions", "4", "--tolerance", str(tolerance),
                        "--max-impulse", "40", "--params", params, "--no-plot", "--quiet"],
                       check=True, stdout=subprocess.DEVNULL)
        env = json.load(open(os.path.join(env_dir, "envelope.json")))
        d = min(env["directions"], key=lambda x: abs(x["angle_deg"] - angle))
        impulses.append(d["impulse_ns"])
        ratios.append(d["impulse_ns"] / target)
    result = {"settings": settings, "params": params, "impulses_ns": impulses, "objective": min(ratios), "tag": tag}
    cache[key] = result
    print(f"tune: {tag} {settings} -> forward {impulses[0]:.2f} N s, lateral single {impulses[1]:.2f} N s,"
          f" objective {min(ratios):.3f}", file=sys.stderr, flush=True)
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="runs/tuning")
    ap.add_argument("--tolerance", type=float, default=1.0)
    ap.add_argument("--rounds", type=int, default=1)
    args = ap.parse_args()
    if not os.access(MBC, os.X_OK):
        print("tune-envelope: build first (scripts/build.sh)", file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    cache = {}
    paper = evaluate({}, args.out, args.tolerance, cache,
                     params=os.path.join(ROOT, "config", "controller-paper.yaml"))
    best = evaluate({}, args.out, args.tolerance, cache)
    shipped = best
    for _ in range(args.rounds):
        for path, values in KNOBS:
            for v in values[1:] + values[:1]:
                cand = copy.deepcopy(best["settings"])
                cand[path] = v
                r = evaluate(cand, args.out, args.tolerance, cache)
                if r["objective"] > best["objective"] + 1e-12:
                    best = r
    report = {"paper": paper, "shipped": shipped, "best": best, "evaluations": list(cache.values()),
              "objectives": OBJECTIVES, "tolerance_ns": args.tolerance}
    with open(os.path.join(args.out, "tuning.json"), "w") as f:
        json.dump(report, f, indent=2)
    print(json.dumps({"paper": paper["impulses_ns"], "shipped": shipped["impulses_ns"], "best": best["impulses_ns"],
                      "best_settings": best["settings"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
