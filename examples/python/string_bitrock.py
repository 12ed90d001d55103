"""A drill string of N lumped elements written in Python, coupled to BitRock.fmu with fmpy.

The string is the equivalent string of the paper split into N equal elements: masses m/N and
inertias J/N joined by axial and torsional springs and dampers N times stiffer (N in series
give the lumped values), driven at the top by the hook (speed v0, weight W0 spread over the
elements) and the top drive (speed omega0). The bit is the last element; BitRock.fmu gives
the rock's loads on it. The lateral motion of the bit stays the lumped one (mass m, k_b, c_b).
With one element this is exactly DBTD.fmu's string, and the run reproduces DBTD.fmu.

What the example shows, in the order of the contract in docs/fmu.md:
- the steady start: every element at its steady stretch and speed, the bit's kinematics on
  BitRock's inputs before fmi2ExitInitializationMode;
- each step: drive on the inputs, read the loads and the held flags, integrate the string,
  keep a held speed at zero (and stop a bit speed that changes sign within a step), set the
  new kinematics, fmi2DoStep;
- fmi2Terminate and fmi2FreeInstance, also on an error.

    python examples/python/string_bitrock.py [--fmu target/fmu/BitRock.fmu] [--elements 5]
        [--rpm 25] [--duration 30] [--step 1e-3] [--csv out.csv] [--set name=value]...

At the default 25 r/min (the paper's other values) the five-element string sticks and slips.
"""

import argparse
import math
import shutil
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

#: The equivalent string of the paper (Appendix B, SI units) and the initial lateral offset:
#: the values DBTD.fmu uses by default (the tests check that they agree).
PAPER_STRING = {
    "m": 4.2e4, "j": 184.0, "k_a": 6.2e5, "k_b": 2.6e5, "k_t": 690.0,
    "c_a": 4.9e3, "c_b": 3.2e3, "c_t": 8.74, "x0": 1.0e-4, "y0": 0.0, "w0": 50e3,
    "omega_kick": 0.05,  # start perturbation of the bit's speed, rad/s
}

KIN = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega"]

#: Columns of the samples the run returns (and of the CSV).
COLUMNS = ["t", "z", "theta", "omega", "held_rotation", "held_axial", "Fz", "TOB", "top_torque"]


def steady_drilling(p):
    """Depth of cut per blade (m), axial force (N) and torque (N m) of steady drilling at
    the nominal speeds, from the interaction's parameters: the bit-rock law with every
    blade cutting the same depth 2 pi v0 / (N omega0)."""
    n = p["n_blades"]
    d = math.tau * p["v0"] / (n * p["omega0"])
    cut = min(d, p["d_ac"])
    la = min(p["kappa"] * d, p["l_am"])
    fz = n * (p["zeta"] * p["eps"] * p["r"] * cut + p["r"] * la * p["sigma"] + p["k_p"] * max(d - p["d_ac"], 0.0))
    tb = n * (0.5 * p["eps"] * p["r"] * p["r"] * cut + 0.5 * p["gamma"] * p["mu"] * p["sigma"] * la * p["r"] * p["r"])
    return d, fz, tb


def _advance(v, a, held, h):
    """Explicit velocity update of the bit: zero while held, and zero where the speed would
    change sign within the step (the bit stops; BitRock then decides whether it sticks)."""
    if held:
        return 0.0
    v1 = v + h * a
    return 0.0 if (v != 0.0 and v1 * v <= 0.0) else v1


class BitRock:
    """BitRock.fmu through fmpy, with its variables addressed by name."""

    def __init__(self, path, name="bit"):
        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.dir = extract(str(path))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(loggingOn=False)

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def start(self, name):
        v = self.vars[name]
        return int(v.start) if v.type == "Integer" else float(v.start)

    def set(self, name, value):
        v = self.vars[name]
        if v.type == "Real":
            self.fmu.setReal(self.vr([name]), [float(value)])
        elif v.type == "Integer":
            self.fmu.setInteger(self.vr([name]), [int(value)])
        else:
            self.fmu.setBoolean(self.vr([name]), [bool(value)])

    def close(self):
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()
            self.fmu.freeLibrary()
            shutil.rmtree(self.dir, ignore_errors=True)


def run_string(bitrock_fmu, string=PAPER_STRING, h=1e-3, duration=30.0, elements=1,
               bitrock_params=None, sample_every=1, events=None):
    """Runs the N-element string with BitRock.fmu at communication step h for `duration`
    seconds. Returns the samples (columns COLUMNS) every `sample_every` steps, t = 0
    included: the bit's z, theta, omega, the held flags, the rock's Fz and TOB, and the
    torque of the top spring (what the top drive feels). If `events` is a list, the
    contact_events output (lateral contact events so far) is appended to it with each
    sample."""
    bitrock_params = dict(bitrock_params or {})
    br = BitRock(bitrock_fmu)
    try:
        return _run(br, string, h, duration, elements, bitrock_params, sample_every, events)
    finally:
        br.close()


def _run(br, s, h, duration, N, bitrock_params, sample_every, events):
    # The interaction's parameters as BitRock will use them: its defaults, then ours.
    p = {n: br.start(n) for n in ["r", "eps", "sigma", "zeta", "mu", "gamma", "kappa", "l_am", "d_ac",
                                  "k_p", "n_blades", "omega0", "v0"]}
    p.update({k: v for k, v in bitrock_params.items() if k in p})
    om0, v0, w0 = p["omega0"], p["v0"], s["w0"]
    m, j, k_b, c_b = s["m"], s["j"], s["k_b"], s["c_b"]
    # Elements: N in series give the lumped stiffness and damping.
    m_e, j_e = m / N, j / N
    ka, ca, kt, ct = N * s["k_a"], N * s["c_a"], N * s["k_t"], N * s["c_t"]

    # Steady start: every element at the nominal speeds, each spring carrying the load below
    # it (the rock's steady Fz minus the weight of the elements below; the torque TOB).
    _, fz0, tb0 = steady_drilling(p)
    z, th = np.zeros(N), np.zeros(N)
    z_up = th_up = 0.0                      # the hook and the top drive start at 0
    for i in range(N):
        z[i] = z_up + (w0 * (N - i) / N - fz0) / ka
        th[i] = th_up - tb0 / kt
        z_up, th_up = z[i], th[i]
    vz, om = np.full(N, v0), np.full(N, om0)
    om[-1] = om0 + s.get("omega_kick", 0.0)
    x, y, vx, vy = s["x0"], s["y0"], 0.0, 0.0
    phi = zh = 0.0
    w_e = w0 / N

    f = br.fmu
    kin_vr = br.vr(KIN)
    drive_vr = br.vr(["F_drive", "T_drive"])
    load_vr = br.vr(["Fx", "Fy", "Fz", "TOB"])
    held_vr = br.vr(["held_rotation", "held_axial"])
    events_vr = br.vr(["contact_events"])
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    for name, value in bitrock_params.items():
        br.set(name, value)
    f.setReal(kin_vr, [x, y, z[-1], th[-1], vx, vy, vz[-1], om[-1]])
    f.exitInitializationMode()

    n = int(round(duration / h))
    out = []
    t = 0.0
    bit = N - 1
    for step in range(n + 1):
        # Spring and damper loads on each element from above (the hook / top drive for the
        # first), and the reaction of the one below; the bit's is the drive BitRock sees.
        fa = np.empty(N)
        ta = np.empty(N)
        for i in range(N):
            vz_up, z_up = (v0, zh) if i == 0 else (vz[i - 1], z[i - 1])
            om_up, th_up = (om0, phi) if i == 0 else (om[i - 1], th[i - 1])
            fa[i] = w_e - ca * (vz[i] - vz_up) - ka * (z[i] - z_up)
            ta[i] = -ct * (om[i] - om_up) - kt * (th[i] - th_up)
        for i in range(N - 1):
            fa[i] += ca * (vz[i + 1] - vz[i]) + ka * (z[i + 1] - z[i])
            ta[i] += ct * (om[i + 1] - om[i]) + kt * (th[i + 1] - th[i])
        fd, td = fa[bit], ta[bit]
        f.setReal(drive_vr, [fd, td])
        fx, fy, fz, tob = f.getReal(load_vr)
        held_rot, held_ax = f.getBoolean(held_vr)
        if step % sample_every == 0:
            top = ct * (om0 - om[0]) + kt * (phi - th[0])
            out.append((step * h, z[bit], th[bit], om[bit], om[bit] == 0.0, vz[bit] == 0.0, fz, tob, top))
            if events is not None:
                events.append(f.getInteger(events_vr)[0])
        if step == n:
            break
        # Explicit step of the string with the loads at t_n; the bit keeps a held speed at 0.
        for i in range(N - 1):
            vz[i] += h * fa[i] / m_e
            om[i] += h * ta[i] / j_e
        vz[bit] = _advance(vz[bit], (fd - fz) / m_e, held_ax, h)
        om[bit] = _advance(om[bit], (td - tob) / j_e, held_rot, h)
        vx = vx + h * (-c_b * vx - k_b * x - fx) / m
        vy = vy + h * (-c_b * vy - k_b * y - fy) / m
        x = x + h * vx
        y = y + h * vy
        z += h * vz
        th += h * om
        phi = phi + 0.5 * h * (om0 + om0)
        zh = zh + 0.5 * h * (v0 + v0)
        # The motion over the step, then the step: BitRock commits it to the history.
        f.setReal(kin_vr, [x, y, z[bit], th[bit], vx, vy, vz[bit], om[bit]])
        f.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    return np.array(out, dtype=float)


def summary(samples, window_start):
    """Mean rate of penetration (m/h), mean bit speed (r/min), held fraction of the
    rotation, and the least and largest bit speed (r/min), over t >= window_start."""
    w = samples[samples[:, 0] >= window_start - 1e-9]
    T = w[-1, 0] - w[0, 0]
    rpm = w[:, 3] * 30.0 / math.pi
    return {
        "rop_m_per_h": (w[-1, 1] - w[0, 1]) / T * 3600.0,
        "rpm": (w[-1, 2] - w[0, 2]) / T * 30.0 / math.pi,
        "held_fraction": float(np.mean(w[:, 4])),
        "min_rpm": float(rpm.min()),
        "max_rpm": float(rpm.max()),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", default="target/fmu/BitRock.fmu", help="BitRock.fmu")
    ap.add_argument("--elements", type=int, default=5, help="lumped elements of the string")
    ap.add_argument("--rpm", type=float, default=25.0, help="top-drive speed, r/min")
    ap.add_argument("--duration", type=float, default=30.0, help="simulated time, s")
    ap.add_argument("--step", type=float, default=1e-3, help="communication step, s")
    ap.add_argument("--csv", help="write the samples here")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="a BitRock parameter (e.g. lateral_cutting=0)")
    a = ap.parse_args(argv)
    if a.elements < 1:
        ap.error("--elements must be at least 1")
    if not 0.0 < a.rpm < 900.0:
        ap.error("--rpm must lie in (0, 900)")
    params = {"omega0": a.rpm * (math.pi / 30.0)}
    for kv in a.set:
        name, _, value = kv.partition("=")
        params[name] = float(value)
    samples = run_string(a.fmu, PAPER_STRING, a.step, a.duration, a.elements, params)
    s = summary(samples, min(0.25 * a.duration, 10.0))
    print(f"{a.elements}-element string with BitRock.fmu, {a.duration} s at {a.step * 1e3:g} ms steps")
    print(f"  mean ROP {s['rop_m_per_h']:.3f} m/h, mean bit speed {s['rpm']:.3f} r/min")
    print(f"  bit speed {s['min_rpm']:.3f} .. {s['max_rpm']:.3f} r/min, rotation held {s['held_fraction']:.4f} of the time")
    if a.csv:
        np.savetxt(a.csv, samples, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.10g")
        print(f"  wrote {a.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
