"""Runs DrillBit.ssp (DrillString.fmu + BitRock.fmu) in existing co-simulation engines, and
DBTD.fmu beside it, and summarizes the runs alike.

    python examples/system/engines.py [--ssp examples/system/DrillBit.ssp] [--duration 20]
        [--step 2e-4] [--engine libcosim|fmpy|all]

libcosim (the Open Simulation Platform's, through `libcosimpy`) reads the SSP archive itself;
fmpy's SSP support (`fmpy.ssp.simulation.simulate_ssp`) reads the same archive. Each returns
samples (t, z, theta, omega, stuck) of the bit at every communication point.
"""

import argparse
import math
import pathlib
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
SSP = ROOT / "examples" / "system" / "DrillBit.ssp"
FMU_DIR = ROOT / "target" / "fmu"
SIGNALS = ["z", "theta", "omega"]


def run_libcosim(ssp, duration, step):
    """libcosim's fixed-step master on the SSP; returns (samples, wall seconds)."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    ns = int(round(step * 1e9))
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=ns)
    s = ex.slave_index_from_instance_name("string")
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(s)}
    n = int(round(duration / step))
    obs = CosimObserver.create_time_series(buffer_size=n + 10)
    ex.add_observer(obs)
    for name in SIGNALS:
        obs.start_time_series(s, vr[name], CosimVariableType.REAL)
    t0 = time.perf_counter()
    if not ex.simulate_until(n * ns):
        raise RuntimeError(f"libcosim stopped: {ex.status()}")
    wall = time.perf_counter() - t0
    cols = []
    for name in SIGNALS:
        times, _, values = obs.time_series_real_samples(s, vr[name], from_step=0,
                                                             sample_count=n + 1)
        cols.append(np.asarray(values))
    t = np.asarray(times) * 1e-9
    m = min(len(t), *(len(c) for c in cols))
    z, th, om = (c[:m] for c in cols)
    return np.column_stack([t[:m], z, th, om, om == 0.0]), wall


def run_fmpy(ssp, duration, step):
    """fmpy's SSP master; returns (samples, wall seconds)."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import ParameterSet, Parameter, read_ssd

    # fmpy reads the components' parameter bindings but applies only a parameter set passed
    # to it, with names prefixed by the component: pass the bindings that way.
    params = []
    for c in read_ssd(str(ssp)).system.elements:
        for b in c.parameterBindings:
            for ps in b.parameterValues:
                params += [Parameter(name=f"{c.name}.{p.name}", type=p.type, value=p.value)
                           for p in ps.parameters]
    t0 = time.perf_counter()
    r = simulate_ssp(str(ssp), stop_time=duration, step_size=step,
                     parameter_set=ParameterSet(name="bindings", parameters=params))
    wall = time.perf_counter() - t0
    # fmpy records the connector values after each step, stamped with the step's start.
    t = r["time"] + step
    z, th, om = (r[f"string.{n}"] for n in SIGNALS)
    return np.column_stack([t, z, th, om, om == 0.0]), wall


def set_value(slave, v, value):
    """Sets variable `v` of `slave` with the setter of its type."""
    if v.type == "Real":
        slave.setReal([v.valueReference], [float(value)])
    elif v.type == "Integer":
        slave.setInteger([v.valueReference], [int(value)])
    else:
        slave.setBoolean([v.valueReference], [bool(value)])


def run_gauss_seidel(string_params, duration, step, bit_params=None):
    """Our own Gauss-Seidel master with fmpy's FMU2Slave: DrillString.fmu steps first, then
    BitRock.fmu with the string's new outputs (the coupling contract's scheme); returns
    (samples, wall seconds)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    kin = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega", "F_drive", "T_drive"]
    slaves = []
    for name, params in (("DrillString", string_params), ("BitRock", bit_params or {})):
        path = FMU_DIR / f"{name}.fmu"
        md = read_model_description(str(path))
        vs = {v.name: v for v in md.modelVariables}
        f = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=name,
                      instanceName=name)
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        for n, value in params.items():
            set_value(f, vs[n], value)
        slaves.append((f, vs))
    (s, sv), (b, bv) = slaves
    vr = lambda vs, names: [vs[n].valueReference for n in names]  # noqa: E731
    s.exitInitializationMode()
    b.setReal(vr(bv, kin), s.getReal(vr(sv, kin)))
    b.exitInitializationMode()
    n = int(round(duration / step))
    out = np.empty((n, 5))
    loads = ["Fx", "Fy", "Fz", "TOB", "T_static_min", "T_static_max", "F_static_min", "F_static_max"]
    held = ["held_rotation", "held_axial"]
    t0 = time.perf_counter()
    for i in range(n):
        s.setReal(vr(sv, loads), b.getReal(vr(bv, loads)))
        s.setBoolean(vr(sv, held), b.getBoolean(vr(bv, held)))
        s.doStep(currentCommunicationPoint=i * step, communicationStepSize=step)
        k = s.getReal(vr(sv, kin))
        b.setReal(vr(bv, kin), k)
        b.doStep(currentCommunicationPoint=i * step, communicationStepSize=step)
        out[i] = ((i + 1) * step, k[2], k[3], k[7], k[7] == 0.0)
    wall = time.perf_counter() - t0
    for f, _ in slaves:
        f.terminate()
        f.freeInstance()
    return out, wall


def run_dbtd(duration, step, params=None):
    """DBTD.fmu alone at communication step `step`; returns (samples, wall seconds)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    path = FMU_DIR / "DBTD.fmu"
    md = read_model_description(str(path))
    vs = {v.name: v for v in md.modelVariables}
    f = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                  modelIdentifier="DBTD", instanceName="dbtd")
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    for name, value in (params or {}).items():
        set_value(f, vs[name], value)
    f.exitInitializationMode()
    vrs = [vs[n].valueReference for n in SIGNALS]
    n = int(round(duration / step))
    out = np.empty((n, 5))
    t0 = time.perf_counter()
    for i in range(n):
        f.doStep(currentCommunicationPoint=i * step, communicationStepSize=step)
        z, th, om = f.getReal(vrs)
        out[i] = ((i + 1) * step, z, th, om, om == 0.0)
    wall = time.perf_counter() - t0
    f.terminate()
    f.freeInstance()
    return out, wall


def ssi(omega, omega0):
    """Stick-slip index: (max - min) / (2 omega0) of the bit speed."""
    return (np.max(omega) - np.min(omega)) / (2.0 * omega0)


def summary(samples, window_start, omega0):
    """Mean ROP (m/h), mean bit speed (rpm), stick fraction and SSI over the window."""
    w = samples[samples[:, 0] >= window_start - 1e-9]
    span = w[-1, 0] - w[0, 0]
    return {
        "rop": (w[-1, 1] - w[0, 1]) / span * 3600.0,
        "rpm": (w[-1, 2] - w[0, 2]) / span * 30.0 / math.pi,
        "stick": float(np.mean(w[:, 4])),
        "ssi": float(ssi(w[:, 3], omega0)),
    }


ENGINES = {"libcosim": run_libcosim, "fmpy": run_fmpy}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ssp", type=pathlib.Path, default=SSP)
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--step", type=float, default=2e-4)
    ap.add_argument("--engine", default="all", choices=["all", *ENGINES])
    ap.add_argument("--omega0", type=float, default=40 * math.pi / 30)
    a = ap.parse_args()
    window = min(0.25 * a.duration, 10.0)
    ref, wall = run_dbtd(a.duration, a.step)
    rows = [("DBTD.fmu", summary(ref, window, a.omega0), a.duration / wall)]
    for name in ENGINES if a.engine == "all" else [a.engine]:
        s, wall = ENGINES[name](a.ssp, a.duration, a.step)
        rows.append((name, summary(s, window, a.omega0), a.duration / wall))
    print(f"{'run':10s} {'ROP m/h':>9s} {'rpm':>8s} {'stick':>7s} {'SSI':>7s} {'RTF':>7s}")
    for name, s, rtf in rows:
        print(f"{name:10s} {s['rop']:9.4f} {s['rpm']:8.3f} {s['stick']:7.4f} {s['ssi']:7.4f} {rtf:7.1f}")


if __name__ == "__main__":
    main()
