#!/usr/bin/env python3
"""Runs the cases of docs/reproduction.md with the dbtd tool and prints markdown tables.

Usage: python3 scripts/reproduce.py [--duration 100] [--tool target/release/dbtd]
"""
import argparse
import json
import os
import subprocess
import tempfile

KEYS = ["stick_fraction", "ssi", "ssfi", "lvii", "f_torsional_hz", "f_axial_hz", "f_lateral_hz", "whirl", "max_lateral_mm", "mean_rop_m_per_h"]


def run(tool, duration, *args):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "s.json")
        p = subprocess.run([tool, "simulate", "-q", "--duration", str(duration), "--summary", out, *args], capture_output=True, text=True)
        if p.returncode != 0:
            return {"error": p.stderr.strip().splitlines()[-1]}
        with open(out) as f:
            return json.load(f)


def fmt(v):
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def table(rows, keys):
    print("| case | " + " | ".join(keys) + " |")
    print("|" + "---|" * (len(keys) + 1))
    for name, s in rows:
        if "error" in s:
            print(f"| {name} | " + s["error"] + " |" + " |" * (len(keys) - 1))
        else:
            print(f"| {name} | " + " | ".join(fmt(s[k]) for k in keys) + " |")
    print()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--tool", default="target/release/dbtd")
    a = ap.parse_args()
    t, d = a.tool, a.duration

    print(f"## Speed sweep, DBTD (defaults: zeta_p = 1, c_contact = 0) and RGD, 18 m/h, 50 kN, {d:g} s\n")
    rows = []
    for rpm in [30, 40, 50, 60, 70, 80, 100, 120, 240, 270]:
        for model in ["rgd", "dbtd"]:
            rows.append((f"{model} {rpm} r/min", run(t, d, "--model", model, "--rpm", str(rpm))))
    table(rows, KEYS)

    print(f"## Literal equations (elastic collision zeta_p = 0, c_contact = 0), {d:g} s\n")
    rows = [(f"literal {rpm} r/min", run(t, d, "--literal", "--rpm", str(rpm))) for rpm in [40, 70, 120, 240, 270]]
    table(rows, KEYS)

    print(f"## Collision damping ratio at 40 and 120 r/min, {d:g} s\n")
    rows = [(f"{rpm} r/min, zeta_p = {z:g}", run(t, d, "--rpm", str(rpm), "--set", f"zeta_p={z}")) for rpm in [40, 120] for z in [0.1, 0.3, 1, 3]]
    table(rows, KEYS)

    print(f"## With lateral contact damping as well (zeta_p = 1), {d:g} s\n")
    rows = [(f"{rpm} r/min, c_contact = {c:g}", run(t, d, "--rpm", str(rpm), "--set", f"c_contact={c}")) for rpm in [40, 120, 270] for c in [1e6, 3e6]]
    table(rows, KEYS)


if __name__ == "__main__":
    main()
