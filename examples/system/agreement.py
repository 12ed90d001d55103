"""Agreement of the engine-run system (one element, Appendix B) with DBTD.fmu, and each
engine's real-time factor, at several communication steps.

    python examples/system/agreement.py [--duration 60] [--steps 2e-4,1e-3,2e-3]
        [--engines libcosim,fmpy] [--rpm 40] [--ensemble 0]

Prints one row per engine and step: mean ROP, mean bit speed, stick fraction, SSI over the
window after the start-up transient (the first quarter, at most 10 s) and their relative
differences from DBTD.fmu at 0.2 ms, and the real-time factor (simulated / wall seconds).
DBTD.fmu's own real-time factor is measured in the same engine (libcosim: DBTD.fmu alone in
an execution; fmpy: its Python step loop).
"""

import argparse
import math
import pathlib
import tempfile
import time

import engines
import make_ssp

RPM = math.pi / 30


def dbtd_in_libcosim(duration, step):
    """Real-time factor of DBTD.fmu alone in libcosim."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    ns = int(round(step * 1e9))
    ex = CosimExecution.from_step_size(step_size=ns)
    ex.add_local_slave(CosimLocalSlave(fmu_path=str(engines.FMU_DIR / "DBTD.fmu"),
                                       instance_name="dbtd"))
    t0 = time.perf_counter()
    ex.simulate_until(int(round(duration / step)) * ns)
    return duration / (time.perf_counter() - t0)


def ensemble(duration, window, n, omega0):
    """DBTD.fmu's statistics when the initial lateral offset x0 = 0.1 mm changes by k 1e-9
    of itself: the spread that no coupling can beat (the motion is chaotic)."""
    import numpy as np

    rows = []
    for k in range(n):
        s, _ = engines.run_dbtd(duration, 2e-4, {"x0": 1e-4 * (1 + k * 1e-9), "omega0": omega0})
        r = engines.summary(s, window, omega0)
        rows.append([r["rop"], r["rpm"], r["stick"], r["ssi"]])
    a = np.array(rows)
    for i, name in enumerate(["ROP m/h", "rpm", "stick", "SSI"]):
        print(f"DBTD.fmu x0 (1 + k 1e-9), k < {n}: {name} mean {a[:, i].mean():.4f}, "
              f"std {a[:, i].std():.4f} ({100 * a[:, i].std() / a[:, i].mean():.1f} %), "
              f"range {a[:, i].min():.4f} to {a[:, i].max():.4f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--steps", default="2e-4,1e-3,2e-3")
    ap.add_argument("--engines", default="libcosim,fmpy")
    ap.add_argument("--ensemble", type=int, default=0,
                    help="also run DBTD.fmu N times with x0 changed by k 1e-9 of itself (k < N): "
                         "the spread of its own statistics")
    ap.add_argument("--rpm", type=float, default=40.0, help="top-drive speed, r/min")
    a = ap.parse_args()
    omega0 = a.rpm * RPM
    window = min(0.25 * a.duration, 10.0)
    if a.ensemble:
        ensemble(a.duration, window, a.ensemble, omega0)
    ssp = pathlib.Path(tempfile.mkdtemp()) / "DrillBit.ssp"
    make_ssp.write_ssp(engines.FMU_DIR, ssp, {"n_elements": 1, "build": 0, "omega0": omega0},
                       a.duration)
    ref_samples, wall = engines.run_dbtd(a.duration, 2e-4, {"omega0": omega0})
    ref = engines.summary(ref_samples, window, omega0)
    print(f"DBTD.fmu 0.2 ms: ROP {ref['rop']:.4f} m/h, {ref['rpm']:.3f} rpm, stick {ref['stick']:.4f}, "
          f"SSI {ref['ssi']:.4f}; RTF fmpy loop {a.duration / wall:.1f}, "
          f"libcosim {dbtd_in_libcosim(a.duration, 2e-4):.1f}")
    print(f"{'engine':9s} {'step ms':>7s} {'ROP':>8s} {'rpm':>8s} {'stick':>7s} {'SSI':>7s} "
          f"{'dROP%':>7s} {'drpm%':>7s} {'dstick%':>8s} {'dSSI%':>7s} {'RTF':>6s}")
    for name in a.engines.split(","):
        for step in [float(s) for s in a.steps.split(",")]:
            try:
                s, wall = engines.ENGINES[name](ssp, a.duration, step)
            except Exception as e:  # the engine stopped: the FMU refused a step
                print(f"{name:9s} {step * 1e3:7.1f} stopped: {type(e).__name__}: {e}", flush=True)
                continue
            r = engines.summary(s, window, omega0)
            d = {k: 100 * (r[k] / ref[k] - 1) if ref[k] else float("nan") for k in r}
            print(f"{name:9s} {step * 1e3:7.1f} {r['rop']:8.4f} {r['rpm']:8.3f} {r['stick']:7.4f} "
                  f"{r['ssi']:7.4f} {d['rop']:7.2f} {d['rpm']:7.2f} {d['stick']:8.1f} {d['ssi']:7.2f} "
                  f"{a.duration / wall:6.1f}", flush=True)


if __name__ == "__main__":
    main()
