"""Where the coupling error at 0.5-2 ms communication steps comes from: the distance of the
Gauss-Seidel system (DrillString.fmu + BitRock.fmu, one element) from DBTD.fmu over the
first seconds, against the communication step h and the profile's angular resolution.

    python examples/system/error_floor.py [--duration 2] [--steps 2e-4,4e-4,6e-4,1e-3,2e-3]
        [--nodes 7200,28800]

For each angular resolution (`angular_nodes` of both DBTD.fmu and BitRock.fmu) and step,
prints the largest |omega - omega_DBTD| / omega0 over the run (lateral cutting off, as in
docs/fmu.md's measurement) and over each quarter of it (how the distance grows in time).
"""

import argparse
import math

import numpy as np

import engines

OMEGA0 = 40 * math.pi / 30


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--steps", default="2e-4,4e-4,6e-4,1e-3,2e-3")
    ap.add_argument("--nodes", default="7200,28800")
    a = ap.parse_args()
    steps = [float(s) for s in a.steps.split(",")]
    print(f"{'nodes':>6s} {'h ms':>5s} {'nodes/step':>10s} {'max |d omega| / omega0':>22s}"
          "   by quarter of the run")
    for nodes in [int(n) for n in a.nodes.split(",")]:
        common = {"angular_nodes": nodes, "lateral_cutting": 0}
        ref, _ = engines.run_dbtd(a.duration, 2e-4, common)
        for h in steps:
            s, _ = engines.run_gauss_seidel({"n_elements": 1, "build": 0}, a.duration, h,
                                            common)
            every = int(round(h / 2e-4))
            r = ref[every - 1::every]
            m = min(len(r), len(s))
            dist = np.abs(s[:m, 3] - r[:m, 3]) / OMEGA0
            quarters = " ".join(f"{q.max():9.2e}" for q in np.array_split(dist, 4))
            crossings = OMEGA0 * h / (2 * math.pi / nodes)
            print(f"{nodes:6d} {h * 1e3:5.1f} {crossings:10.2f} {dist.max():22.3e}   {quarters}",
                  flush=True)


if __name__ == "__main__":
    main()
