#!/usr/bin/env python3
"""Plots of a talos_plan result folder: CoM vs reference, contact forces (the seed's Fig. 6)
and the visual error over time. Reads <dir>/trajectory.csv and <dir>/signals.csv, writes
<dir>/com.png, <dir>/forces.png, <dir>/visual_error.png."""
import argparse
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")
    if len(rows) < 2:
        sys.exit(f"{path}: no data rows")
    header = rows[0]
    cols = {name: [] for name in header}
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            sys.exit(f"{path}: line {line}: {len(row)} fields, header has {len(header)}")
        for name, value in zip(header, row):
            try:
                cols[name].append(float(value))
            except ValueError:
                sys.exit(f"{path}: line {line}, column {name}: '{value}' is not a number")
    return cols


def need(cols, path, *names):
    for n in names:
        if n not in cols:
            sys.exit(f"{path}: missing column '{n}'")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("dir", type=Path, help="talos_plan --out folder")
    args = ap.parse_args()
    traj_path, sig_path = args.dir / "trajectory.csv", args.dir / "signals.csv"
    traj, sig = read_csv(traj_path), read_csv(sig_path)
    need(sig, sig_path, "t", "com_x", "com_y", "com_z", "com_ref_x", "com_ref_y", "com_ref_z")
    t = sig["t"]

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
    for ax, c in zip(axes, "xyz"):
        ax.plot(t, sig[f"com_{c}"], label="CoM")
        ax.plot(t, sig[f"com_ref_{c}"], "--", label="reference")
        ax.set_ylabel(f"{c} [m]")
        ax.grid(True)
    axes[0].legend()
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Centre of mass vs reference")
    fig.tight_layout()
    fig.savefig(args.dir / "com.png", dpi=120)

    contacts = [("right_hand", "right hand (3D)"), ("left_foot", "left foot"), ("right_foot", "right foot")]
    fig, axes = plt.subplots(len(contacts), 1, sharex=True, figsize=(8, 8))
    for ax, (name, title) in zip(axes, contacts):
        need(traj, traj_path, f"f_{name}_x", f"f_{name}_y", f"f_{name}_z")
        for c, colour in zip("xyz", ["tab:blue", "tab:orange", "tab:green"]):
            ax.plot(traj["t"], traj[f"f_{name}_{c}"], color=colour, label=c)
        ax.set_title(title)
        ax.set_ylabel("force [N]")
        ax.grid(True)
    axes[0].legend()
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Contact forces in the contact frames (cf. the seed's Fig. 6)")
    fig.tight_layout()
    fig.savefig(args.dir / "forces.png", dpi=120)

    fig, ax = plt.subplots(figsize=(8, 4))
    for i in range(4):
        need(sig, sig_path, f"visual_err_px_{i}")
        ax.plot(t, sig[f"visual_err_px_{i}"], label=f"point {i}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("image error [px]")
    ax.set_yscale("log")
    ax.grid(True, which="both")
    ax.legend()
    fig.suptitle("Visual error |s - s*| per point")
    fig.tight_layout()
    fig.savefig(args.dir / "visual_error.png", dpi=120)


if __name__ == "__main__":
    main()
