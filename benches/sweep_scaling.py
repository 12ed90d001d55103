#!/usr/bin/env python3
"""Sweep throughput: the native `dbtd sweep` with --jobs 1 and --jobs 2, and
scripts/dask_sweep.py (DBTD.fmu through fmpy on a LocalCluster of 2 worker processes),
for the same cases (default: DBTD and RGD at 40, 80, 120, 160 r/min, 10 s each).

    .venv/bin/python benches/sweep_scaling.py [--duration 10] [--rpm 40,80,120,160]

Prints cases per second of each and the Dask driver's overhead per case against the
native sweep: in wall time per case (whole runs, including the cluster's start-up) and in
the per-case run time (the wall_seconds column: the FMU with its 1 ms communication steps
and Python sampling against the native stepping loop)."""

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DBTD = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")),
                    "release", "dbtd")
FMU = os.path.join(ROOT, "target", "fmu", "DBTD.fmu")


def wall_column(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return sum(float(r["wall_seconds"]) for r in rows) / len(rows), len(rows)


def timed(cmd):
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", default="10")
    ap.add_argument("--rpm", default="40,80,120,160")
    ap.add_argument("--model", default="dbtd,rgd")
    a = ap.parse_args()
    axes = ["--model", a.model, "--rpm", a.rpm, "--duration", a.duration]
    d = tempfile.mkdtemp(prefix="dbtd-sweep-bench-")
    res = {}
    for jobs in (1, 2):
        out = os.path.join(d, f"native{jobs}.csv")
        w = timed([DBTD, "sweep", *axes, "--out", out, "-q", "--jobs", str(jobs)])
        res[f"native --jobs {jobs}"] = (w, *wall_column(out), jobs)
    out = os.path.join(d, "dask.csv")
    w = timed([sys.executable, os.path.join(ROOT, "scripts", "dask_sweep.py"), *axes,
               "--out", out, "--fmu", FMU, "--workers", "2"])
    res["dask, 2 local workers"] = (w, *wall_column(out), 2)
    n = res["native --jobs 1"][2]
    print(f"{n} cases ({a.model} x {a.rpm} r/min, {a.duration} s each), {os.cpu_count()} cores")
    print(f"{'':24} {'wall s':>8} {'cases/s':>8} {'run s/case':>11}")
    for k, (w, per, n, _) in res.items():
        print(f"{k:24} {w:8.2f} {n / w:8.2f} {per:11.3f}")
    wd, pd, n, par = res["dask, 2 local workers"]
    wn, pn, _, _ = res["native --jobs 2"]
    print(f"dask overhead per case against native --jobs 2: "
          f"{(wd - wn) * par / n:.3f} s of worker time (wall), "
          f"{pd - pn:.3f} s in the run itself ({pd / pn:.2f}x the native run)")


if __name__ == "__main__":
    main()
