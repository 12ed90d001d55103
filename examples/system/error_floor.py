"""Where the coupling error at 0.5-2 ms communication steps comes from: the distance of the
Gauss-Seidel system (DrillString.fmu + BitRock.fmu, one element) from DBTD.fmu over the
first seconds, against the communication step h and the profile's angular resolution.

    python examples/system/error_floor.py [--duration 2] [--steps 2e-4,4e-4,6e-4,1e-3,2e-3]
        [--nodes 7200,28800]

For each angular resolution (`angular_nodes` of both DBTD.fmu and BitRock.fmu) and step,
prints the largest |omega - omega_DBTD| / omega0 over the run (lateral cutting off, as in
docs/fmu.md's measurement), and the same distance for DBTD.fmu against itself with x0
changed by 1e-9 of itself (W0 sets the initial stretch: how far a tiny perturbation grows in the same time).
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
    print(f"{'nodes':>6s} {'h ms':>5s} {'nodes/step':>10s} {'max |d omega| / omega0':>22s}")
    for nodes in [int(n) for n in a.nodes.split(",")]:
        common = {"angular_nodes": nodes, "lateral_cutting": 0}
        ref, _ = engines.run_dbtd(a.duration, 2e-4, common)
        kick, _ = engines.run_dbtd(a.duration, 2e-4, {**common, "w0": 5e4 * (1 + 1e-9)})
        d = np.max(np.abs(kick[:, 3] - ref[:, 3])) / OMEGA0
        print(f"{nodes:6d} {'W0+1e-9':>5s} {'':>10s} {d:22.3e}")
        for h in steps:
            s, _ = engines.run_gauss_seidel({"n_elements": 1, "build": 0}, a.duration, h,
                                            common)
            every = int(round(h / 2e-4))
            r = ref[every - 1::every]
            m = min(len(r), len(s))
            d = np.max(np.abs(s[:m, 3] - r[:m, 3])) / OMEGA0
            crossings = OMEGA0 * h / (2 * math.pi / nodes)
            print(f"{nodes:6d} {h * 1e3:5.1f} {crossings:10.2f} {d:22.3e}", flush=True)


if __name__ == "__main__":
    main()
