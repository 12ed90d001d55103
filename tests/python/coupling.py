"""Helpers of the coupling tests: DBTD.fmu's run and summaries beside the string of
examples/python/string_bitrock.py (with one element, the core's own string and stepping)
coupled to BitRock.fmu. The coupled run is the example's code, imported, not a copy."""

import math
import sys

import numpy as np

from conftest import BITROCK, ROOT

sys.path.insert(0, str(ROOT / "examples" / "python"))
from string_bitrock import PAPER_STRING, run_string  # noqa: E402


def string_params(dbtd_slave):
    """The string's parameters (the keys of the example's PAPER_STRING) and the nominal
    top-drive speed, from DBTD.fmu's start values."""
    p = {n: float(dbtd_slave.vars[n].start) for n in PAPER_STRING}
    p["omega0"] = float(dbtd_slave.vars["omega0"].start)
    return p


def run_coupled(p, h, duration, bitrock_params, sample_every=1, elements=1, events=None):
    """The example's string (examples/python/string_bitrock.py) with BitRock.fmu: samples
    (t, z, theta, omega, stuck, ...) every `sample_every` steps. If `events` is a list,
    BitRock.fmu's contact_events output is appended to it with each sample."""
    return run_string(BITROCK, p, h, duration, elements, bitrock_params, sample_every, events)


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
