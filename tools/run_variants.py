#!/usr/bin/env python3
"""Runs talos_sim on the paper scenario and the robustness variants of the simulator issue
(one run each, without plots) and prints a Markdown table of the outcomes from each run's
metrics.json. Extra arguments go to every talos_sim run, e.g. `--output-latency-ms 20` for
runs that repeat to the bit whatever the host's load. `--stances-from DIR` runs each variant
from the stance.json an earlier suite's look wrote in DIR/<variant> (`talos_sim --stance-from`):
the same runs without the looks' plans."""
import argparse
import json
import pathlib
import subprocess
import sys

VARIANTS = {
    "paper": [],
    "table_070": ["--table-height", "0.70"],
    "table_080": ["--table-height", "0.80"],
    "shift_x+10": ["--target-shift", "0.10", "0", "0"],
    "shift_x-10": ["--target-shift", "-0.10", "0", "0"],
    "shift_y+10": ["--target-shift", "0", "0.10", "0"],
    "shift_y-10": ["--target-shift", "0", "-0.10", "0"],
    "camera": ["--pixel-noise", "0.5", "--latency-frames", "1", "--drop-rate", "0.1"],
    "push": ["--push-force", "30", "0", "0", "--push-time", "6", "--push-duration", "0.1"],
}


def row(name, m):
    outcome = f"fell at {m['fall_time_s']:.2f} s" if m["fell"] else ("success" if m["task_success"] else "no success")
    return (f"| {name} | {outcome} | {m['visual_error_px_final']:.2f} | {m['hand_position_error_m']:.3f} | "
            f"{m['hand_force_peak_n']:.0f} | {m['hand_force_peak_10ms_n']:.0f} | {m['foot_slip_m']:.3f} | "
            f"{m['replan_ms_p50']:.1f} / {m['replan_ms_p99']:.1f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="results/variants", help="folder of the runs' folders (default: %(default)s)")
    parser.add_argument("--sim", default="build/bin/talos_sim", help="talos_sim binary (default: %(default)s)")
    parser.add_argument("--only", nargs="+", choices=sorted(VARIANTS), help="run these variants only")
    parser.add_argument("--stances-from", help="folder of an earlier suite: each variant from its DIR/<variant>/stance.json")
    args, extra = parser.parse_known_args()
    if not pathlib.Path(args.sim).is_file():
        sys.exit(f"run_variants: no talos_sim at '{args.sim}' (build first, or pass --sim)")
    lines = ["| Variant | Outcome | px final | hand error (m) | force peak (N) | 10 ms peak (N) | foot slip (m) | replan p50 / p99 (ms) |",
             "|---|---|---|---|---|---|---|---|"]
    for name, flags in VARIANTS.items():
        if args.only and name not in args.only:
            continue
        out = pathlib.Path(args.out) / name
        cmd = [args.sim, "--scenario", "paper", "--no-plots", "--out", str(out), *flags, *extra]
        if args.stances_from:
            stance = pathlib.Path(args.stances_from) / name / "stance.json"
            if not stance.is_file():
                sys.exit(f"run_variants: --stances-from: no {stance}")
            cmd += ["--stance-from", str(stance)]
        print(" ".join(cmd), file=sys.stderr, flush=True)
        if subprocess.run(cmd, stdout=subprocess.DEVNULL).returncode != 0:
            sys.exit(f"run_variants: '{' '.join(cmd)}' failed")
        with open(out / "metrics.json") as f:
            lines.append(row(name, json.load(f)))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
