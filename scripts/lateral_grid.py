#!/usr/bin/env python3
"""Convergence of the sampled lateral wall (docs/model.md, "Lateral trajectory history").

Usage: python3 scripts/lateral_grid.py [--duration 100] [--jobs 2]
           [--tool target/release/dbtd] [--polyline OLD/target/release/dbtd]

Runs `dbtd simulate` at 40, 70, 120 and 270 r/min with the default grid (angular_nodes =
7200: 1800 wall bins) and with one twice as fine (14400: 3600 bins), each from five initial
lateral offsets x0 = 0.08 ... 0.12 mm, and prints for SSI, stick fraction, LVII and the
whirl rate the mean and the range over the offsets: the indices of a chaotic motion move
with its start, so a grid is judged by where the spread of its runs lies, not by one run.
With --polyline (a build of the tool from before the wall was sampled, whose wall is the
polyline through every node's tips) the same runs of that build are added.
"""
import argparse
import json
import os
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor

SPEEDS = [40, 70, 120, 270]
KEYS = ["ssi", "stick_fraction", "lvii", "whirl_rate_turns_per_s"]
OFFSETS = ["0.00008", "0.00009", "0.0001", "0.00011", "0.00012"]


def run(tool, duration, rpm, extra):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "s.json")
        subprocess.run([tool, "simulate", "-q", "--rpm", str(rpm), "--duration", str(duration),
                        "--summary", out, *extra], capture_output=True, text=True)
        with open(out) as f:
            return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--tool", default="target/release/dbtd")
    ap.add_argument("--polyline", default=None)
    a = ap.parse_args()
    variants = [("grid 1800", a.tool, []),
                ("grid 3600", a.tool, ["--set", "angular_nodes=14400"])]
    if a.polyline:
        variants.append(("polyline (before)", a.polyline, []))
    cases = [(rpm, name, tool, extra + ["--set", f"x0={x0}"])
             for rpm in SPEEDS for name, tool, extra in variants for x0 in OFFSETS]
    with ThreadPoolExecutor(a.jobs) as ex:
        results = list(ex.map(lambda c: run(c[2], a.duration, c[0], c[3]), cases))
    runs = {}
    for (rpm, name, _, _), r in zip(cases, results):
        runs.setdefault((rpm, name), []).append(r)
    print(f"{a.duration:g} s runs from x0 = 0.08, 0.09, 0.10, 0.11, 0.12 mm (summary window:"
          " the second half): mean and range [min, max] of the runs that did not stop\n")
    print("| r/min | wall | runs | " + " | ".join(KEYS) + " |")
    print("|---|---|---|" + "---|" * len(KEYS))
    for rpm in SPEEDS:
        for name, _, _ in variants:
            ok = [r for r in runs[(rpm, name)] if "error" not in r]
            cells = []
            for k in KEYS:
                v = [r[k] for r in ok]
                cells.append(f"{sum(v) / len(v):.3g} [{min(v):.3g}, {max(v):.3g}]" if v else "-")
            print(f"| {rpm} | {name} | {len(ok)} of {len(OFFSETS)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
