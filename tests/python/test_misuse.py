"""Misuse returns errors (raised by fmpy as exceptions) without crashing the process."""

import ctypes
import math

import pytest
from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
    fmi2CallbackFreeMemoryTYPE

from conftest import BITROCK, DBTD, ERR, assert_bad_values_refused, assert_call_order_enforced


def test_wrong_call_order(slave_factory):
    assert_call_order_enforced(slave_factory(DBTD))


def test_bad_values_and_references(slave_factory):
    s = slave_factory(DBTD)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    assert_bad_values_refused(s, "m", "omega0", "WOB")
    s.set(n_blades=0)  # accepted as a value, refused by the physics at exit
    with pytest.raises(ERR):
        s.fmu.exitInitializationMode()
    s.set(n_blades=4)
    s.fmu.exitInitializationMode()
    with pytest.raises(ERR):
        s.set(m=1000.0)  # fixed parameter after initialization
    with pytest.raises(ERR):
        s.fmu.getReal([424242])
    with pytest.raises(ERR):
        s.fmu.doStep(0.0, -1e-3)
    with pytest.raises(ERR):
        s.fmu.doStep(0.0, 0.0)
    with pytest.raises(ERR):
        s.fmu.doStep(0.5, 1e-3)  # not where the last step ended
    with pytest.raises(ERR):
        s.fmu.doStep(math.nan, 1e-3)
    s.set(omega0=3.0)  # inputs may change
    s.step(1e-3)
    with pytest.raises(ERR):
        s.fmu.getDirectionalDerivative([s.vr(["WOB"])[0]], [s.vr(["w0"])[0]], [1.0])
    # Nothing above changed the state: outputs are finite and steps go on.
    assert all(math.isfinite(v) for v in s.reals(["z", "omega", "WOB", "d_l[1]", "d_l[16]"]))
    s.step(1e-3)


def test_drift_tolerance(slave_factory):
    """Communication points accumulated by repeated addition (as importers do) drift from
    i * h; the FMU accepts them and runs the same whole internal steps as at the exact
    points, so the results are bitwise those of an undrifted run."""
    drifted, exact = slave_factory(DBTD, "drifted"), slave_factory(DBTD, "exact")
    drifted.init()
    exact.init()
    t = 0.0
    drift = 0.0
    for i in range(100):
        drifted.fmu.doStep(t, 0.001)
        t += 0.001
        exact.fmu.doStep(i * 0.001, (i + 1) * 0.001 - i * 0.001)
        drift = max(drift, abs(t - (i + 1) * 0.001))
    names = ["x", "y", "z", "theta", "vz", "omega", "WOB", "TOB"]
    assert drifted.reals(names) == exact.reals(names)
    # Next steps from the drifted point and from the exact one are both accepted.
    drifted.fmu.doStep(0.1, 0.001)
    exact.fmu.doStep(t, 0.001)
    assert drifted.reals(names) == exact.reals(names)
    # The accepted drift is a round-off tolerance, not a licence: a point a tenth of an
    # internal step off is refused.
    with pytest.raises(ERR):
        drifted.fmu.doStep(0.101 + 2e-5, 0.001)


def test_instantiate_refusals():
    from fmpy import read_model_description
    from conftest import unzipped
    import os
    md = read_model_description(str(DBTD))
    lib = ctypes.CDLL(os.path.join(unzipped(DBTD), "binaries", "linux64", "DBTD.so"))
    lib.fmi2Instantiate.restype = ctypes.c_void_p
    lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                    ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
    messages = []

    def log(env, name, status, category, fmt, *args):
        messages.append(status)

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(log)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(lambda n, s: None)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(lambda p: None)
    p = ctypes.byref(cb)
    g = md.guid.encode()
    assert lib.fmi2Instantiate(b"x", 0, g, None, p, 0, 0) is None  # Model Exchange
    assert lib.fmi2Instantiate(b"x", 1, b"{not-a-guid}", None, p, 0, 0) is None
    assert lib.fmi2Instantiate(b"x", 1, g, None, None, 0, 0) is None  # null callbacks
    assert messages.count(3) == 2  # two refusals were logged as errors
    c = lib.fmi2Instantiate(b"x", 1, g, None, p, 0, 0)
    assert c
    lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    lib.fmi2FreeInstance(c)
    # Null instance handles are refused, not dereferenced.
    lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    assert lib.fmi2DoStep(None, 0.0, 1e-3, 1) == 3


def test_bitrock_held_torque_equals_applied(slave_factory):
    """At zero speed with the applied torque within the static range, TOB is the applied one."""
    s = slave_factory(BITROCK)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(omega=0.0)
    s.fmu.exitInitializationMode()
    lo, hi = s.get("T_static_min", "T_static_max")
    assert hi > lo
    for frac in (0.1, 0.5, 0.9):
        tq = lo + frac * (hi - lo)
        s.set(T_drive=tq)
        tob, held = s.get("TOB", "held_rotation")
        assert held and tob == tq
    s.set(T_drive=hi + 100.0)
    tob, held = s.get("TOB", "held_rotation")
    assert not held and tob == pytest.approx(hi)
    with pytest.raises(ERR):
        s.set(theta=math.nan)
