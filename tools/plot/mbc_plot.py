#!/usr/bin/python3
"""Figures of one mbc run in the manner of Lee & Goswami's Fig. 8.

Reads the CSV files written by `mbc plot` (MBC_CONTROLLER_STATUS.csv,
MBC_SIM_TRUTH.csv, sole_frames.csv in CSV_DIR) and writes PNGs to OUT_DIR:
com.png, cop.png, momentum.png, forces.png, tick.png. The push interval
(from the simulator's applied push force) is shaded on the time plots.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    """Columns of a CSV file as numpy arrays (non-numeric columns skipped)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    cols = {}
    for i, name in enumerate(header):
        try:
            cols[name] = np.array([float(r[i]) for r in body])
        except ValueError:
            pass
    return cols


def push_intervals(truth):
    """(start, end) of each interval with a non-zero push force [s]."""
    if not truth or "push_force_0" not in truth:
        return []
    t = truth["utime"] * 1e-6
    f = np.sqrt(sum(truth["push_force_%d" % i] ** 2 for i in range(3)))
    on = f > 0
    out = []
    i = 0
    while i < len(on):
        if on[i]:
            j = i
            while j + 1 < len(on) and on[j + 1]:
                j += 1
            out.append((t[i], t[j]))
            i = j + 1
        else:
            i += 1
    return out


def shade(ax, pushes):
    for k, (a, b) in enumerate(pushes):
        ax.axvspan(a, b, color="tab:red", alpha=0.15, label="push" if k == 0 else None)


def sole_coordinates(cop_world, utime, frames, foot):
    """CoP in the sole frame (x forward, y left) of one foot, NaN where unknown."""
    index = {int(u): k for k, u in enumerate(frames["utime"])}
    out = np.full((len(utime), 2), np.nan)
    for k, u in enumerate(utime):
        j = index.get(int(u))
        if j is None:
            continue
        p = np.array([frames["%s_p_%d" % (foot, i)][j] for i in range(3)])
        R = np.array([frames["%s_R_%d" % (foot, i)][j] for i in range(9)]).reshape(3, 3)
        out[k] = (R.T @ (cop_world[k] - p))[:2]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv_dir")
    ap.add_argument("out_dir")
    ap.add_argument("--sole-size", nargs=2, type=float, default=[0.22, 0.12], metavar=("LENGTH", "WIDTH"))
    args = ap.parse_args()

    status_path = os.path.join(args.csv_dir, "MBC_CONTROLLER_STATUS.csv")
    if not os.path.exists(status_path):
        print("mbc_plot: %s missing (no controller status in the log)" % status_path, file=sys.stderr)
        return 1
    st = read_csv(status_path)
    truth_path = os.path.join(args.csv_dir, "MBC_SIM_TRUTH.csv")
    truth = read_csv(truth_path) if os.path.exists(truth_path) else {}
    frames = read_csv(os.path.join(args.csv_dir, "sole_frames.csv"))
    os.makedirs(args.out_dir, exist_ok=True)
    pushes = push_intervals(truth)
    t = st["utime"] * 1e-6
    written = []

    def save(fig, name):
        path = os.path.join(args.out_dir, name)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

    # CoM against its desired point.
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(9, 7))
    for i, ax in enumerate(axes):
        ax.plot(t, st["com_%d" % i], label="CoM")
        ax.plot(t, st["com_desired_%d" % i], "--", label="desired")
        shade(ax, pushes)
        ax.set_ylabel("%s [m]" % "xyz"[i])
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best")
    axes[0].set_title("Centre of mass (MBC_CONTROLLER_STATUS com, com_desired)")
    axes[-1].set_xlabel("time [s]")
    save(fig, "com.png")

    # Each foot's CoP inside its sole.
    L, W = args.sole_size
    fig, axes = plt.subplots(1, 2, figsize=(10, 5))
    for f, (foot, name) in enumerate([("l", "left"), ("r", "right")]):
        ax = axes[f]
        ax.plot([-L / 2, L / 2, L / 2, -L / 2, -L / 2], [-W / 2, -W / 2, W / 2, W / 2, -W / 2], "k-", lw=1.5,
                label="sole %.2f x %.2f m" % (L, W))
        if truth and frames:
            loaded = truth["foot_loaded_%d" % f] > 0
            cop = np.stack([truth["foot_cop_%d_%d" % (f, i)] for i in range(3)], axis=1)
            d = sole_coordinates(cop, truth["utime"], frames, foot)
            ax.plot(d[loaded, 0], d[loaded, 1], ".", ms=2, label="simulator CoP")
        if frames:
            fz = st["foot_force_%d_2" % f]
            cop = np.stack([st["foot_cop_%d_%d" % (f, i)] for i in range(3)], axis=1)
            d = sole_coordinates(cop, st["utime"], frames, foot)
            ax.plot(d[fz > 0, 0], d[fz > 0, 1], ".", ms=2, alpha=0.6, label="controller CoP")
        ax.set_aspect("equal")
        ax.set_xlim(-0.75 * L, 0.75 * L)
        ax.set_ylim(-0.9 * W, 0.9 * W)
        ax.set_xlabel("sole x (forward) [m]")
        ax.set_ylabel("sole y (left) [m]")
        ax.set_title("%s foot CoP" % name)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    save(fig, "cop.png")

    # Desired and admissible momentum rates.
    fig, axes = plt.subplots(2, 3, sharex=True, figsize=(12, 6))
    for row, (q, unit) in enumerate([("ldot", "N"), ("kdot", "N m")]):
        for i in range(3):
            ax = axes[row][i]
            ax.plot(t, st["%s_desired_%d" % (q, i)], label="desired")
            ax.plot(t, st["%s_admissible_%d" % (q, i)], "--", label="admissible")
            shade(ax, pushes)
            ax.set_title("%s %s [%s]" % (q, "xyz"[i], unit))
            ax.grid(True, alpha=0.3)
    axes[0][0].legend(loc="best", fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("Momentum rates: desired (Eq. 3-4) and admissible (Eq. 5-6)")
    fig.tight_layout()
    save(fig, "momentum.png")

    # Foot forces: the controller's plan and the simulator's contact force.
    fig, axes = plt.subplots(2, 3, sharex=True, figsize=(12, 6))
    for f, name in enumerate(["left", "right"]):
        for i in range(3):
            ax = axes[f][i]
            ax.plot(t, st["foot_force_%d_%d" % (f, i)], label="controller")
            if truth:
                ax.plot(truth["utime"] * 1e-6, truth["foot_wrench_%d_%d" % (f, 3 + i)], "--", label="simulator")
            shade(ax, pushes)
            ax.set_title("%s foot f%s [N]" % (name, "xyz"[i]))
            ax.grid(True, alpha=0.3)
    axes[0][0].legend(loc="best", fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    fig.tight_layout()
    save(fig, "forces.png")

    # Controller tick time.
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [3, 1]})
    us = st["tick_compute_us"]
    axes[0].plot(t, us, lw=0.7)
    shade(axes[0], pushes)
    axes[0].set_xlabel("time [s]")
    axes[0].set_ylabel("tick compute time [us]")
    axes[0].grid(True, alpha=0.3)
    axes[1].hist(us, bins=60, orientation="horizontal")
    axes[1].set_xlabel("ticks")
    p50, p99 = np.percentile(us, [50, 99])
    axes[0].set_title("tick time: p50 %.1f us, p99 %.1f us, max %.1f us" % (p50, p99, us.max()))
    fig.tight_layout()
    save(fig, "tick.png")

    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
