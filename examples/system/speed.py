"""Real-time factor of the coupled system (DrillString.fmu + BitRock.fmu) in each engine,
for 1, 20 and 200 elements, beside DBTD.fmu in the same engine.

    python examples/system/speed.py [--duration 10] [--step 2e-4] [--elements 1,20,200]
        [--engines libcosim,fmpy,gauss-seidel]

Real-time factor = simulated seconds / wall seconds of the stepping alone (loading and
initialization excluded). The machine's other load shows in the figures: run it on a
quiet machine.
"""

import argparse
import pathlib
import tempfile

import agreement
import engines
import make_ssp


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--step", type=float, default=2e-4)
    ap.add_argument("--elements", default="1,20,200")
    ap.add_argument("--engines", default="libcosim,fmpy,gauss-seidel")
    a = ap.parse_args()
    names = a.engines.split(",")
    d, h = a.duration, a.step
    print(f"{'run':34s} {'RTF':>7s}")
    if "libcosim" in names:
        print(f"{'DBTD.fmu in libcosim':34s} {agreement.dbtd_in_libcosim(d, h):7.1f}", flush=True)
    if "fmpy" in names or "gauss-seidel" in names:
        _, wall = engines.run_dbtd(d, h)
        print(f"{'DBTD.fmu in an fmpy step loop':34s} {d / wall:7.1f}", flush=True)
    tmp = pathlib.Path(tempfile.mkdtemp())
    for n in [int(x) for x in a.elements.split(",")]:
        params = {"n_elements": n, "build": 0 if n == 1 else 1}
        ssp = tmp / f"DrillBit{n}.ssp"
        make_ssp.write_ssp(engines.FMU_DIR, ssp, params, stop=d, step=h)
        for name in names:
            label = f"system, {n} element{'s' if n > 1 else ''}, {name}"
            try:
                if name == "gauss-seidel":
                    _, wall = engines.run_gauss_seidel(params, d, h)
                else:
                    _, wall = engines.ENGINES[name](ssp, d, h)
            except Exception as e:  # the engine could not run it
                print(f"{label:34s} stopped: {type(e).__name__}", flush=True)
                continue
            print(f"{label:34s} {d / wall:7.1f}", flush=True)


if __name__ == "__main__":
    main()
