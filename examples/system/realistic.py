"""A realistic string in the engine-run system: 4000 m of 5 in drill pipe and 200 m of
6.75 in collars, 20 to 200 elements, against one element, at 20 r/min.

    python examples/system/realistic.py [--elements 1,20,50,100,200] [--duration 90]
        [--step 2e-4] [--figure docs/figures/system_realistic.png]

Runs each string with BitRock.fmu under a Gauss-Seidel master (`engines.run_gauss_seidel`:
the coupling contract's scheme; libcosim's Jacobi master damps the stick phases, see
docs/system.md), finds the stick-slip period (median time
between the starts of successive stick phases after the transient) and prints it beside
the torsional wave travel time L / sqrt(G / rho) and the lumped estimate 2 pi sqrt(J / k).
The figure shows the bit speed of each run (needs matplotlib).
"""

import argparse
import math
import pathlib

import numpy as np

import engines

ROOT = pathlib.Path(__file__).resolve().parents[2]
RPM = math.pi / 30
G, RHO = 79.3e9, 7850.0
INCH = 0.0254


def polar(od, id_):
    return math.pi / 32 * (od**4 - id_**4)


def stick_period(samples, after, omega0):
    """Median time between successive stick onsets after `after` s (None if fewer than 3).

    A stick phase starts when the bit speed falls below 2 % of the top drive's and ends when
    it exceeds half of it (hysteresis: a Jacobi master makes the speed flicker at zero)."""
    onsets, stuck = [], False
    for t, om in zip(samples[:, 0], samples[:, 3]):
        if not stuck and om < 0.02 * omega0:
            stuck = True
            if t > after:
                onsets.append(t)
        elif stuck and om > 0.5 * omega0:
            stuck = False
    if len(onsets) < 3:
        return None, len(onsets)
    return float(np.median(np.diff(onsets))), len(onsets)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", default="1,20,50,100,200")
    ap.add_argument("--duration", type=float, default=90.0)
    ap.add_argument("--step", type=float, default=2e-4)
    ap.add_argument("--rpm", type=float, default=20.0)
    ap.add_argument("--figure", type=pathlib.Path, default=ROOT / "docs" / "figures" / "system_realistic.png")
    a = ap.parse_args()
    c = math.sqrt(G / RHO)
    travel = 4200.0 / c
    j_pipe = RHO * polar(5 * INCH, 4.276 * INCH) * 4000
    j_bha = RHO * polar(6.75 * INCH, 2.8125 * INCH) * 200
    k_t = 1 / (4000 / (G * polar(5 * INCH, 4.276 * INCH)) + 200 / (G * polar(6.75 * INCH, 2.8125 * INCH)))
    lumped = 2 * math.pi * math.sqrt((j_bha + j_pipe / 3) / k_t)
    print(f"torsional wave travel time L / sqrt(G / rho) = {travel:.3f} s (4 L / c = {4 * travel:.2f} s); "
          f"lumped period 2 pi sqrt((J_BHA + J_pipe / 3) / k_t) = {lumped:.2f} s (k_t = {k_t:.1f} N m/rad)")
    runs = []
    for spec in a.elements.split(","):
        n = int(spec)
        params = {"n_elements": n, "build": 1, "omega0": a.rpm * RPM}
        s, wall = engines.run_gauss_seidel(params, a.duration, a.step, {"omega0": a.rpm * RPM})
        period, count = stick_period(s, 0.3 * a.duration, a.rpm * RPM)
        runs.append((f"{n} element{'s' if n > 1 else ''} from the sections: stick-slip period "
                     f"{'%.1f s' % period if period else 'not measured (too few stick phases)'}", s))
        print(f"n = {n:4d}: stick fraction {np.mean(s[:, 4]):.3f}, stick-slip period "
              f"{'%.2f s' % period if period else 'none'} ({count} stick onsets), "
              f"bit speed {s[:, 3].min() / RPM:.1f} to {s[:, 3].max() / RPM:.1f} rpm, "
              f"RTF {a.duration / wall:.1f}", flush=True)
    # The paper's single element (Appendix B) at the same speed, for comparison.
    s, wall = engines.run_gauss_seidel({"n_elements": 1, "build": 0, "omega0": a.rpm * RPM},
                                       a.duration, a.step, {"omega0": a.rpm * RPM})
    period, count = stick_period(s, 0.3 * a.duration, a.rpm * RPM)
    runs.append((f"Appendix B single element (the paper's lumped string): stick-slip period "
                 f"{'%.1f s' % period if period else 'not measured'}", s))
    print(f"Appendix B single element: stick fraction {np.mean(s[:, 4]):.3f}, period "
          f"{'%.2f s' % period if period else 'none'} ({count} onsets), bit speed "
          f"{s[:, 3].min() / RPM:.1f} to {s[:, 3].max() / RPM:.1f} rpm")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure")
        return
    fig, axes = plt.subplots(len(runs), 1, figsize=(10, 1.8 * len(runs)), sharex=True)
    for ax, (label, s) in zip(axes, runs):
        every = max(1, int(0.01 / a.step))
        ax.plot(s[::every, 0], s[::every, 3] / RPM, lw=0.7)
        ax.axhline(a.rpm, color="grey", lw=0.5, ls="--")
        ax.set_ylabel("bit rpm")
        ax.set_title(label, fontsize=9, loc="left")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"DrillString.fmu + BitRock.fmu (Gauss-Seidel), {a.rpm:g} r/min: 4000 m 5 in pipe + 200 m collars\n"
                 f"torsional wave travel time {travel:.2f} s, 4 L / c = {4 * travel:.1f} s, "
                 f"lumped period {lumped:.1f} s", fontsize=10)
    fig.tight_layout()
    a.figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.figure, dpi=90)
    print(f"wrote {a.figure}")


if __name__ == "__main__":
    main()
