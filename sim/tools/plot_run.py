#!/usr/bin/env python3
"""Plots of one talos_sim run: CoM and its reference, contact forces on the right hand (as in the
seed's Fig. 6), visual error per point, replan latency histogram. Reads <dir>/signals.csv and
<dir>/replans.csv, writes <dir>/{com,hand_force,visual_error,replan_latency}.png."""
import argparse
import csv
import json
import os
import sys


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        sys.exit(f"{path}: empty")
    header, data = rows[0], rows[1:]
    cols = {h: [] for h in header}
    for r in data:
        for h, x in zip(header, r):
            cols[h].append(float(x))
    return cols


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("run_dir", help="talos_sim output folder")
    args = ap.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("plot_run.py: python3-matplotlib is not installed (apt-get install python3-matplotlib)")

    s = read_csv(os.path.join(args.run_dir, "signals.csv"))
    r = read_csv(os.path.join(args.run_dir, "replans.csv"))
    meta = {}
    mpath = os.path.join(args.run_dir, "metrics.json")
    if os.path.exists(mpath):
        with open(mpath) as f:
            meta = json.load(f)
    title = f"{meta.get('scenario', '')} / {meta.get('controller', '')}"
    t = s["t"]

    fig, axs = plt.subplots(3, 1, sharex=True, figsize=(7, 6))
    for ax, c in zip(axs, "xyz"):
        ax.plot(t, s[f"com_{c}"], label="CoM")
        ax.plot(t, s[f"com_ref_{c}"], "--", label="reference")
        ax.set_ylabel(f"{c} [m]")
    axs[0].legend()
    axs[0].set_title(f"centre of mass, {title}")
    axs[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(args.run_dir, "com.png"), dpi=110)

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for c in "xyz":
        ax.plot(t, s[f"hand_f{c}"], label=f"f{c}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force on the right hand [N]")
    ax.set_title(f"right-hand contact force (world axes), {title}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.run_dir, "hand_force.png"), dpi=110)

    fig, ax = plt.subplots(figsize=(7, 3.5))
    i = 0
    while f"vis_err_{i}" in s:
        ax.plot(t, s[f"vis_err_{i}"], label=f"point {i}")
        i += 1
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|s - s*| [px]")
    ax.set_yscale("log")
    ax.set_title(f"visual error per point, {title}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.run_dir, "visual_error.png"), dpi=110)

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ms = r["compute_ms"]
    if ms:
        ax.hist(ms, bins=40)
    if "deadline_ms" in meta:
        ax.axvline(meta["deadline_ms"], color="r", linestyle="--", label="frame period")
        ax.legend()
    ax.set_xlabel("replan compute time [ms]")
    ax.set_ylabel("replans")
    ax.set_title(f"replan latency ({len(ms)} replans), {title}")
    fig.tight_layout()
    fig.savefig(os.path.join(args.run_dir, "replan_latency.png"), dpi=110)


if __name__ == "__main__":
    main()
