#!/usr/bin/env python3
"""Moving-ground envelopes (ground-envelope.json files of `mbc ground-envelope`).

Each envelope is drawn as the largest ridden amplitude [m] of its family's
support motion against the motion's period [s]; a failure's cause is marked
at the amplitude that failed; where nothing failed, the search's upper end is
dotted. Beside each, dashed, its LIPM bound
A_max(T) = d (1 + k) / k, k = (2 pi / T)^2 z / g: the amplitude that needs a
ZMP offset of d (sole centre to toe or heel, or to its side) to ride.

usage: mbc_ground_envelope_plot.py OUT.png GROUND.json[=LABEL] [GROUND.json[=LABEL] ...]
"""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

G = 9.81


def bound(z, d, period):
    k = (2 * math.pi / period) ** 2 * z / G
    return d * (1 + k) / k


def main():
    if len(sys.argv) < 3 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(sys.argv) >= 2 and sys.argv[1] in ("-h", "--help") else 2
    out = sys.argv[1]
    fig, ax = plt.subplots(figsize=(7.0, 4.8))
    top = 0.0
    for spec in sys.argv[2:]:
        path, _, label = spec.partition("=")
        with open(path) as f:
            env = json.load(f)
        rows = sorted(env["periods"], key=lambda p: p["period_s"])
        if not rows:
            print(f"mbc_ground_envelope_plot: {path}: no periods", file=sys.stderr)
            return 1
        name = label or "%s (%s)" % (env.get("family", path), path)
        periods = [p["period_s"] for p in rows]
        ridden = [p["amplitude_m"] for p in rows]
        line, = ax.plot(periods, ridden, marker="o", label=name)
        for p in rows:
            if p.get("fails_because"):
                ax.annotate(p["fails_because"], (p["period_s"], p["fails_at_m"]), fontsize=7,
                            color=line.get_color(), ha="center", va="bottom")
                ax.plot([p["period_s"]], [p["fails_at_m"]], "x", color=line.get_color())
        if any(not p.get("fails_because") for p in rows):
            ax.axhline(env["max_amplitude_m"], color=line.get_color(), linestyle=":",
                       linewidth=1, label="upper end of the search (nothing failed below it)")
        lo, hi = min(periods), max(periods)
        ts = [lo + (hi - lo) * i / 100 for i in range(101)] if hi > lo else [lo]
        bs = [bound(env["com_height_m"], env["edge_distance_m"], t) for t in ts]
        ax.plot(periods, [p["bound_m"] for p in rows], "_", color=line.get_color(),
                markersize=12)
        ax.plot(ts, bs, "--", color=line.get_color(), linewidth=1,
                label="LIPM bound d(1+k)/k, d = %.3f m, z = %.2f m"
                % (env["edge_distance_m"], env["com_height_m"]))
        top = max(top, max(ridden), max(p["fails_at_m"] for p in rows),
                  min(max(bs), 4 * max(max(ridden), 0.05)))
    ax.set_xlabel("period of the support motion [s]")
    ax.set_ylabel("amplitude [m]")
    ax.set_ylim(0, 1.1 * top)
    ax.set_title("largest ridden support amplitude (x: smallest that failed, and why)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
