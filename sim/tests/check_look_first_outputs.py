#!/usr/bin/env python3
"""Checks what `talos_sim --target-shift 0.1 0 0 --hand-offsets 0.12 -0.08` (the look-first stance) wrote:
stance.json has the look's measurement of the world's shift (to 1 mm, from every frame of its
second half), the one candidate's converged plan, and the hand point moved by its offset from the
task's; metrics.json's hand target is that point, and the controller's estimate of the
targets is of what the look left. With --stance-from-run, the same run from that stance.json
(`--stance-from`) must repeat it: the same signals.csv to the byte, the same hand target and
target estimate, and no look (no stance.json). Exit status 1 names the first failed check."""
import argparse
import json
import math
import pathlib
import sys


def fail(msg):
    print(f"check_look_first_outputs: {msg}", file=sys.stderr)
    sys.exit(1)


def load(path):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("out", help="talos_sim's --out folder")
    ap.add_argument("--task-hand-point", type=float, nargs=2, default=[0.40, -0.42], help="m, the task file's")
    ap.add_argument("--offset", type=float, nargs=2, default=[0.12, -0.08])
    ap.add_argument("--shift", type=float, nargs=3, default=[0.1, 0.0, 0.0])
    ap.add_argument("--stance-from-run", help="the --out folder of the run from the first one's stance.json")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    s = load(out / "stance.json")
    m = load(out / "metrics.json")
    if s.get("look_fits") != 15:
        fail(f"stance.json: look_fits {s.get('look_fits')!r}, expected 15 (0.5 s at 30 Hz)")
    if math.dist(s["target_shift_measured_m"], a.shift) > 1e-3:
        fail(f"stance.json: measured shift {s['target_shift_measured_m']} is not within 1 mm of {a.shift}")
    if s["target_shift_world_m"] != a.shift:
        fail(f"stance.json: world shift {s['target_shift_world_m']}, expected {a.shift}")
    cands = s.get("candidates", [])
    if len(cands) != 1 or s.get("best") != 0 or cands[0]["offset_m"] != a.offset or cands[0]["converged"] is not True:
        fail(f"stance.json: candidates {cands}, best {s.get('best')!r}: expected one converged at {a.offset}")
    want = [a.task_hand_point[0] + a.offset[0], a.task_hand_point[1] + a.offset[1]]
    if math.dist(s["hand_point_m"][:2], want) > 1e-9:
        fail(f"stance.json: hand point {s['hand_point_m']}, expected {want}")
    if m.get("hand_target_m") != s["hand_point_m"]:
        fail(f"metrics.json: hand_target_m {m.get('hand_target_m')!r}, not the stance's {s['hand_point_m']}")
    if not m.get("target_estimate_error_m", 1) < 5e-3:
        fail(f"metrics.json: target_estimate_error_m {m.get('target_estimate_error_m')!r}: the look's shift was not planned")
    if a.stance_from_run:
        check_stance_from_run(out, m, pathlib.Path(a.stance_from_run))


def check_stance_from_run(out, m, again):
    if (again / "stance.json").exists():
        fail(f"{again}: stance.json written: the run from a stance looked again")
    n = load(again / "metrics.json")
    for key in ("hand_target_m", "target_estimate_error_m", "visual_error_px_final", "hand_force_peak_n"):
        if n.get(key) != m.get(key):
            fail(f"{again}/metrics.json: {key} {n.get(key)!r}, the look's run {m.get(key)!r}")
    try:
        same = (again / "signals.csv").read_bytes() == (out / "signals.csv").read_bytes()
    except OSError as e:
        fail(str(e))
    if not same:
        fail(f"{again}/signals.csv differs from {out}/signals.csv: the run from the stance is not the look's")


if __name__ == "__main__":
    main()
