"""A one-element lumped drill string (the core's Eq. 1 and its explicit stepping) coupled to
BitRock.fmu, for the coupling tests and the example in docs/fmu.md."""

import math

import numpy as np

from conftest import BITROCK, Slave

KIN = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega"]


def string_params(dbtd_slave):
    """The string's parameters and the nominal inputs, from DBTD.fmu's start values."""
    p = {n: float(dbtd_slave.vars[n].start) for n in
         ["m", "j", "k_a", "k_b", "k_t", "c_a", "c_b", "c_t", "x0", "y0", "r", "eps", "sigma", "zeta",
          "mu", "gamma", "kappa", "l_am", "d_ac", "k_p"]}
    p["n_blades"] = int(dbtd_slave.vars["n_blades"].start)
    for n in ["omega0", "v0", "w0"]:
        p[n] = float(dbtd_slave.vars[n].start)
    return p


def steady_drilling(p):
    """Depth of cut, axial force and torque of steady drilling (as the core computes them)."""
    n = p["n_blades"]
    d = math.tau * p["v0"] / (n * p["omega0"])
    cut = min(d, p["d_ac"])
    la = min(p["kappa"] * d, p["l_am"])
    fz = n * (p["zeta"] * p["eps"] * p["r"] * cut + p["r"] * la * p["sigma"] + p["k_p"] * max(d - p["d_ac"], 0.0))
    tb = n * (0.5 * p["eps"] * p["r"] * p["r"] * cut + 0.5 * p["gamma"] * p["mu"] * p["sigma"] * la * p["r"] * p["r"])
    return d, fz, tb


def _advance(v, a, held, h):
    if held:
        return 0.0
    v1 = v + h * a
    return 0.0 if (v != 0.0 and v1 * v <= 0.0) else v1


def run_coupled(p, h, duration, bitrock_params, sample_every=1, events=None):
    """Runs the string with BitRock.fmu at communication step h; returns samples (t, z,
    theta, omega, stuck) every `sample_every` steps. Scheme: loads at t_n from the
    kinematics k_n and drive at t_n; string step to k_{n+1}; set k_{n+1}; fmi2DoStep.
    If `events` is a list, BitRock.fmu's contact_events output is appended to it with
    each sample."""
    br = Slave(BITROCK, "bitrock")
    m, j = p["m"], p["j"]
    k_a, c_a, k_t, c_t, k_b, c_b = p["k_a"], p["c_a"], p["k_t"], p["c_t"], p["k_b"], p["c_b"]
    om0, v0, w0 = p["omega0"], p["v0"], p["w0"]
    _, fz0, tb0 = steady_drilling(p)
    x, y = p["x0"], p["y0"]
    z, th = (w0 - fz0) / k_a, -tb0 / k_t
    vx = vy = 0.0
    vz, om = v0, om0
    phi = zh = 0.0
    kin_vr = br.vr(KIN)
    drive_vr = br.vr(["F_drive", "T_drive"])
    load_vr = br.vr(["Fx", "Fy", "Fz", "TOB"])
    held_vr = br.vr(["held_rotation", "held_axial"])
    events_vr = br.vr(["contact_events"])
    f = br.fmu
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    br.set(**bitrock_params)
    f.setReal(kin_vr, [x, y, z, th, vx, vy, vz, om])
    f.exitInitializationMode()
    n = int(round(duration / h))
    out = []
    t = 0.0
    for i in range(n + 1):
        fd = w0 - c_a * (vz - v0) - k_a * (z - zh)
        td = -c_t * (om - om0) - k_t * (th - phi)
        f.setReal(drive_vr, [fd, td])
        if i % sample_every == 0:
            out.append((i * h, z, th, om, om == 0.0))
            if events is not None:
                events.append(f.getInteger(events_vr)[0])
        if i == n:
            break
        fx, fy, fz, tob = f.getReal(load_vr)
        held_rot, held_ax = f.getBoolean(held_vr)
        vz = _advance(vz, (fd - fz) / m, held_ax, h)
        om = _advance(om, (td - tob) / j, held_rot, h)
        vx = vx + h * (-c_b * vx - k_b * x - fx) / m
        vy = vy + h * (-c_b * vy - k_b * y - fy) / m
        x = x + h * vx
        y = y + h * vy
        z = z + h * vz
        th = th + h * om
        phi = phi + 0.5 * h * (om0 + om0)
        zh = zh + 0.5 * h * (v0 + v0)
        f.setReal(kin_vr, [x, y, z, th, vx, vy, vz, om])
        f.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    br.close()
    return np.array(out)


def run_dbtd(slave, h, duration, sample_every=1, events=None):
    """DBTD.fmu at communication step h: samples (t, z, theta, omega, stuck), and its
    contact_events output appended to `events` with each sample if that is a list."""
    vrs = slave.vr(["z", "theta", "omega"])
    stuck_vr = slave.vr(["stuck"])
    events_vr = slave.vr(["contact_events"])
    n = int(round(duration / h))
    out = []
    for i in range(n + 1):
        if i > 0:
            slave.step(h)
        if i % sample_every == 0:
            z, th, om = slave.fmu.getReal(vrs)
            out.append((i * h, z, th, om, bool(slave.fmu.getBoolean(stuck_vr)[0])))
            if events is not None:
                events.append(slave.fmu.getInteger(events_vr)[0])
    return np.array(out)


def summary(samples, window_start, omega0):
    """Mean ROP (m/h), mean rpm, stick fraction and SSI over the window."""
    from conftest import ssi
    w = samples[samples[:, 0] >= window_start - 1e-9]
    dt = w[1, 0] - w[0, 0]
    T = w[-1, 0] - w[0, 0]
    return {
        "rop": (w[-1, 1] - w[0, 1]) / T * 3600.0,
        "rpm": (w[-1, 2] - w[0, 2]) / T * 30.0 / math.pi,
        "stick": float(np.mean(w[:, 4])),
        "ssi": ssi(w[:, 3], dt, omega0),
    }
