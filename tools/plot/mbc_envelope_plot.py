#!/usr/bin/env python3
"""Polar plot of push-recovery envelopes (envelope.json files of `mbc envelope`).

Each envelope is drawn as the largest survivable impulse [N s] per push
direction (0 deg = forward, +x; 90 deg = left, +y). The first file's LIPM
bounds are drawn for reference: dashed, the ankle strategy's bound for a push
of that file's duration T (m w d * wT / (1 - exp(-wT)), w = sqrt(g / z), d the
CoM's distance to the support edge); dotted, the instantaneous capture bound
m d w that it tends to as T goes to zero (both with a marker per direction,
so that a shard's few directions show them too). Where a search saw a trial
survive above a fall (monotonic false), an open circle marks the largest
impulse survived in that direction.

usage: mbc_envelope_plot.py OUT.png ENVELOPE.json[=LABEL] [ENVELOPE.json[=LABEL] ...]
"""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def closed(values):
    return values + values[:1]


def main():
    if len(sys.argv) < 3 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(sys.argv) >= 2 and sys.argv[1] in ("-h", "--help") else 2
    out = sys.argv[1]
    fig = plt.figure(figsize=(6.4, 6.4))
    ax = fig.add_subplot(projection="polar")
    first = None
    for spec in sys.argv[2:]:
        path, _, label = spec.partition("=")
        with open(path) as f:
            env = json.load(f)
        dirs = env["directions"]
        if not dirs:
            print(f"mbc_envelope_plot: {path}: no directions", file=sys.stderr)
            return 1
        theta = closed([math.radians(d["angle_deg"]) for d in dirs])
        impulse = closed([d["impulse_ns"] for d in dirs])
        line, = ax.plot(theta, impulse, marker="o", markersize=3, label=label or path)
        above = [d for d in dirs if not d.get("monotonic", True)]
        if above:
            ax.plot([math.radians(d["angle_deg"]) for d in above],
                    [d["largest_survived_ns"] for d in above], linestyle="none", marker="o",
                    markersize=6, markerfacecolor="none", color=line.get_color(),
                    label="%s: survived above a fall" % (label or path))
        if first is None:
            first = (theta, closed([d["capture_bound_ns"] for d in dirs]),
                     closed([d.get("ankle_bound_ns", d["capture_bound_ns"]) for d in dirs]),
                     env.get("push_duration_s", 0))
    ax.plot(first[0], first[2], "k--", linewidth=1, marker="+", markersize=6,
            label="ankle-strategy bound for a %.2f s push (LIPM)" % first[3])
    ax.plot(first[0], first[1], "k:", linewidth=1, marker="x", markersize=4,
            label="instantaneous capture bound (LIPM)")
    ax.set_theta_zero_location("N")  # forward up
    ax.set_theta_direction(1)         # counter-clockwise: left is 90 deg
    ax.set_title("largest survivable push impulse [N s]\n(0 deg forward, 90 deg left)")
    ax.legend(loc="lower left", bbox_to_anchor=(-0.1, -0.15), fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
