#!/usr/bin/env python3
"""Convergence of the sampled lateral wall (docs/model.md, "Lateral trajectory history").

Usage: python3 scripts/lateral_grid.py [--duration 100] [--jobs 2] [--starts 15]
           [--speeds 40,70,120,270] [--set NAME=VALUE ...]
           [--tool target/release/dbtd] [--before OLD/target/release/dbtd --before-name NAME]

Runs `dbtd simulate` at 40, 70, 120 and 270 r/min with the default grid (angular_nodes =
7200: 450 wall bins) and with one twice as fine (14400: 900 bins), each from `--starts`
initial lateral offsets x0 evenly from 0.06 to 0.14 mm, and prints for SSI, stick
fraction, LVII and the whirl rate the mean, its standard error and the range over the
runs that did not stop: the indices of a chaotic motion move with its start, so a grid is
judged by where the runs lie, not by one run. With --before (a build of the tool with
another wall, e.g. the polyline wall of main 2588690's predecessor, or a trial stride) the
same runs of that build, at its default grid and twice as fine, are added. --set passes
parameters to every run (e.g. `--set c_contact=3e6` for the strongly damped case).
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor

SPEEDS = [40, 70, 120, 270]
KEYS = ["ssi", "stick_fraction", "lvii", "whirl_rate_turns_per_s"]
FINE = ["--set", "angular_nodes=14400"]


def run(tool, duration, rpm, extra):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "s.json")
        subprocess.run([tool, "simulate", "-q", "--rpm", str(rpm), "--duration", str(duration),
                        "--summary", out, *extra], capture_output=True, text=True)
        with open(out) as f:
            return json.load(f)


def cell(v):
    """Mean +- standard error [min, max] of the values v."""
    if not v:
        return "-"
    se = statistics.stdev(v) / len(v) ** 0.5 if len(v) > 1 else 0.0
    return f"{statistics.mean(v):.3g} ± {se:.2g} [{min(v):.3g}, {max(v):.3g}]"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--starts", type=int, default=15)
    ap.add_argument("--tool", default="target/release/dbtd")
    ap.add_argument("--before", default=None)
    ap.add_argument("--before-name", default="before")
    ap.add_argument("--speeds", default=",".join(map(str, SPEEDS)))
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    a = ap.parse_args()
    speeds = [int(v) for v in a.speeds.split(",")]
    given = [x for kv in a.set for x in ("--set", kv)]
    offsets = [f"{0.00006 + 0.00008 * i / max(a.starts - 1, 1):.7f}" for i in range(a.starts)]
    variants = [("default grid", a.tool, []), ("twice as fine", a.tool, FINE)]
    if a.before:
        variants += [(f"{a.before_name}, default grid", a.before, []),
                     (f"{a.before_name}, twice as fine", a.before, FINE)]
    cases = [(rpm, name, tool, given + extra + ["--set", f"x0={x0}"])
             for rpm in speeds for name, tool, extra in variants for x0 in offsets]
    with ThreadPoolExecutor(a.jobs) as ex:
        results = list(ex.map(lambda c: run(c[2], a.duration, c[0], c[3]), cases))
    runs = {}
    for (rpm, name, _, _), r in zip(cases, results):
        runs.setdefault((rpm, name), []).append(r)
    print(f"{a.duration:g} s runs from {a.starts} offsets x0 = 0.06 ... 0.14 mm (summary window:"
          " the second half): mean ± standard error [min, max] of the runs that did not stop"
          + (f"; {' '.join(a.set)}" if a.set else "") + "\n")
    print("| r/min | wall | runs | " + " | ".join(KEYS) + " |")
    print("|---|---|---|" + "---|" * len(KEYS))
    for rpm in speeds:
        for name, _, _ in variants:
            ok = [r for r in runs[(rpm, name)] if "error" not in r]
            cells = [cell([r[k] for r in ok]) for k in KEYS]
            print(f"| {rpm} | {name} | {len(ok)} of {a.starts} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
