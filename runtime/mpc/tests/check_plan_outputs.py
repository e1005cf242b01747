#!/usr/bin/env python3
"""Checks what `talos_plan --task paper.yaml --out DIR` wrote: metrics.json holds every field the
runtime issue asks for, with the paper plan's outcome (converged, under 2 px, the hand on its
point, torques within their limits); trajectory.csv has time, q, v, tau and the contact forces at
every node; the three plots exist. Exit status 1 names the first failed check."""
import argparse
import csv
import json
import math
import pathlib
import sys


def fail(msg):
    print(f"check_plan_outputs: {msg}", file=sys.stderr)
    sys.exit(1)


def number(m, key):
    v = m.get(key)
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
        fail(f"metrics.json: '{key}' is {v!r}, not a finite number")
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("out", help="talos_plan's --out folder")
    ap.add_argument("--nq", type=int, default=39)
    ap.add_argument("--nv", type=int, default=38)
    ap.add_argument("--nu", type=int, default=32)
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    try:
        m = json.loads((out / "metrics.json").read_text())
    except (OSError, ValueError) as e:
        fail(f"metrics.json: {e}")
    if m.get("converged") is not True:
        fail(f"metrics.json: converged is {m.get('converged')!r}")
    if number(m, "iterations") < 1:
        fail("metrics.json: no iteration")
    for key in ("solve_time_s", "cost_final", "hand_position_error_m", "com_tracking_error_rms_m",
                "max_joint_limit_violation", "max_torque_ratio", "hand_force_peak_n", "hand_force_final_n"):
        number(m, key)
    cam = m.get("camera_intrinsics", {})
    for key in ("width", "height", "fx", "fy", "cx", "cy"):
        number(cam, key)
    px = m.get("visual_error_px_final", {})
    if len(px.get("per_point", [])) != 4:
        fail("metrics.json: visual_error_px_final.per_point does not hold 4 points")
    if abs(max(px["per_point"]) - number(px, "max")) > 1e-9:
        fail("metrics.json: visual_error_px_final.max is not the largest point's")
    # The paper plan's outcome (1.92 px, 0.1 mm, torque ratio 0.996, 1.4 mrad past a limit).
    if px["max"] > 2.0:
        fail(f"the plan ends {px['max']:.2f} px off the desired image positions")
    if m["hand_position_error_m"] > 0.005:
        fail(f"the hand ends {m['hand_position_error_m']:.4f} m off its table point")
    if m["max_torque_ratio"] > 1.0 + 1e-9:
        fail(f"a torque exceeds its limit ({m['max_torque_ratio']:.3f} of it)")
    if m["max_joint_limit_violation"] > 0.01:
        fail(f"a joint is {m['max_joint_limit_violation']:.4f} rad past its limit")
    with (out / "trajectory.csv").open() as f:
        rows = list(csv.reader(f))
    head = rows[0]
    want = ["t"] + [f"q{i}" for i in range(a.nq)] + [f"v{i}" for i in range(a.nv)]
    if head[:len(want)] != want:
        fail("trajectory.csv: the columns do not start with t, q0.., v0..")
    taus = [c for c in head if c.startswith("tau_")]
    forces = [c for c in head if c.startswith("f_")]
    if len(taus) != a.nu or not forces:
        fail(f"trajectory.csv: {len(taus)} torque columns (want {a.nu}), {len(forces)} force columns")
    nodes = number(m, "nodes")
    if not nodes - 2 <= len(rows) - 1 <= nodes:  # impact nodes have no torques of their own
        fail(f"trajectory.csv: {len(rows) - 1} rows for {nodes} nodes")
    times = [float(r[0]) for r in rows[1:]]
    if any(later < earlier for earlier, later in zip(times, times[1:])):
        fail("trajectory.csv: time goes back")
    for png in ("com.png", "forces.png", "visual_error.png"):
        p = out / png
        if not p.is_file() or p.read_bytes()[:8] != b"\x89PNG\r\n\x1a\n":
            fail(f"{png}: missing or not a PNG")
    print(f"check_plan_outputs: {out}: {px['max']:.2f} px, {len(rows) - 1} rows, {len(head)} columns: ok")


if __name__ == "__main__":
    main()
