#!/usr/bin/env python3
"""Prints the kernel benchmark table (median us per call, generated vs reference) from the
JSON of bench_kernels, with the targets of the code-generator issue."""
import argparse
import json
import sys

# Target (us) per kernel on TALOS reduced, single thread: half of Pinocchio v3.7.0 on this machine kind.
TARGETS = {
    "rnea": 2.0, "crba": 1.5, "forward_dynamics": 4.5, "rnea_derivatives": 8.0,
    "forward_dynamics_derivatives": 18.0, "contact_dynamics_2x6d": 6.0,
    "contact_dynamics_2x6d_derivatives": 33.0,
}


def medians(path):
    with open(path) as f:
        data = json.load(f)
    out = {}
    for b in data["benchmarks"]:
        name = b.get("run_name", b["name"])
        if b.get("aggregate_name", "median") != "median":
            continue
        scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
        out[name] = b["real_time"] * scale
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("json", help="output of bench_kernels --benchmark_out=<file> --benchmark_out_format=json")
    args = parser.parse_args()
    m = medians(args.json)
    kernels = [n[: -len("_generated")] for n in m if n.endswith("_generated")]
    print(f"{'kernel':36} {'generated us':>12} {'reference us':>12} {'speed-up':>9} {'target us':>9}  met")
    for k in kernels:
        g, r = m[k + "_generated"], m.get(k + "_reference")
        t = TARGETS.get(k)
        met = "" if t is None else ("yes" if g <= t else "NO")
        print(f"{k:36} {g:12.3f} {r if r else float('nan'):12.2f} {r / g if r else float('nan'):8.0f}x "
              f"{t if t else float('nan'):9.1f}  {met}")


if __name__ == "__main__":
    sys.exit(main())
