"""DrillString.fmu + BitRock.fmu as a system: one element equals DBTD.fmu bitwise under a
Gauss-Seidel master, the SSP runs in libcosim and in fmpy's SSP master, bad systems and bad
strings are refused, states restore."""

import math
import pathlib
import sys

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import BITROCK, DBTD, FMU_DIR, Slave

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "examples" / "system"))
import engines  # noqa: E402
import make_ssp  # noqa: E402

STRING = FMU_DIR / "DrillString.fmu"
KIN = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega"]
LOADS = ["Fx", "Fy", "Fz", "TOB", "T_static_min", "T_static_max", "F_static_min", "F_static_max"]
HELD = ["held_rotation", "held_axial"]


def test_drill_string_fmu_validates():
    assert validate_fmu(str(STRING)) == []


def gauss_seidel(h, steps, string_params=None, bit_params=None):
    """String first, then the bit with the string's new outputs: the contract's scheme."""
    s, b = Slave(STRING, "string"), Slave(BITROCK, "bit")
    for x, p in ((s, string_params), (b, bit_params)):
        x.fmu.setupExperiment(startTime=0.0)
        x.fmu.enterInitializationMode()
        x.set(**(p or {}))
    s.fmu.exitInitializationMode()
    out_vr = s.vr(KIN + ["F_drive", "T_drive"])
    b.fmu.setReal(b.vr(KIN + ["F_drive", "T_drive"]), s.fmu.getReal(out_vr))
    b.fmu.exitInitializationMode()
    rows = []
    for i in range(steps):
        s.fmu.setReal(s.vr(LOADS), b.fmu.getReal(b.vr(LOADS)))
        s.fmu.setBoolean(s.vr(HELD), b.fmu.getBoolean(b.vr(HELD)))
        s.fmu.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
        k = s.fmu.getReal(out_vr)
        b.fmu.setReal(b.vr(KIN + ["F_drive", "T_drive"]), k)
        b.fmu.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
        rows.append(k[2:4] + [k[7]])
    return np.array(rows), s, b


@pytest.mark.parametrize("rpm", [40.0, 20.0])
def test_one_element_system_is_dbtd_fmu_bitwise(rpm):
    """At any top-drive speed: the string's steady start carries the bit loads of its
    inputs (at 20 r/min they differ from the defaults' 40 r/min ones)."""
    h, steps = 2e-4, 10000
    omega0 = {"omega0": rpm * math.pi / 30}
    sys_rows, _, _ = gauss_seidel(h, steps, omega0, omega0)
    d = Slave(DBTD, "dbtd")
    d.fmu.setupExperiment(startTime=0.0)
    d.fmu.enterInitializationMode()
    d.set(**omega0)
    d.fmu.exitInitializationMode()
    vr = d.vr(["z", "theta", "omega"])
    ref = []
    for i in range(steps):
        d.fmu.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
        ref.append(d.fmu.getReal(vr))
    assert np.array_equal(sys_rows, np.array(ref))


def test_realistic_string_runs_with_substeps_and_stick_contract():
    rows, s, _ = gauss_seidel(1e-3, 2000, {"build": 1, "n_elements": 40, "omega0": 30 * math.pi / 30})
    assert s.fmu.getInteger(s.vr(["substeps"]))[0] >= 1
    assert np.all(np.isfinite(rows))
    # The bit turns on average near the top drive's speed once the torsional wave is through.
    mean = (rows[-1, 1] - rows[500, 1]) / (1500 * 1e-3)
    assert 0.5 * math.pi < mean < 1.5 * math.pi


@pytest.fixture(scope="module")
def ssp(tmp_path_factory):
    out = tmp_path_factory.mktemp("ssp") / "DrillBit.ssp"
    make_ssp.write_ssp(FMU_DIR, out, {"n_elements": 1, "build": 0}, stop=20.0, step=2e-4)
    return out


def test_libcosim_runs_the_ssp_close_to_dbtd(ssp):
    ref, _ = engines.run_dbtd(20.0, 2e-4)
    run, _ = engines.run_libcosim(ssp, 20.0, 2e-4)
    assert len(run) >= 0.99 * len(ref)
    a, b = engines.summary(ref, 5.0, 40 * math.pi / 30), engines.summary(run, 5.0, 40 * math.pi / 30)
    # Over 5-20 s of a growing 40 r/min stick-slip the delayed (Jacobi) coupling's means
    # stay within a few per cent of the monolithic model's (3.4 % in ROP with the sampled
    # lateral wall); a broken coupling is off by far more.
    assert abs(b["rop"] / a["rop"] - 1) < 0.05, (a, b)
    assert abs(b["rpm"] / a["rpm"] - 1) < 0.05, (a, b)
    # Jacobi: the loads are one communication step late, so the runs differ (not a copy).
    assert not np.array_equal(run[:1000, 3], ref[:1000, 3])


def test_fmpy_ssp_master_runs_the_ssp(ssp):
    run, _ = engines.run_fmpy(ssp, 2.0, 2e-4)
    assert len(run) >= 10000  # fmpy adds float steps: 10001 here
    assert np.all(np.isfinite(run[:, 1:4]))
    # fmpy starts every connector at 0 (no exchange at initialization), so its first step
    # gives the string no bit loads and the bit a jump to theta = 0: the run is not DBTD's,
    # but the bit still drills and turns near the top drive's speed.
    rpm = (run[-1, 2] - run[0, 2]) / (run[-1, 0] - run[0, 0]) * 30 / math.pi
    rop = (run[-1, 1] - run[0, 1]) / (run[-1, 0] - run[0, 0]) * 3600
    assert 30 < rpm < 50 and 9 < rop < 36, (rpm, rop)


def test_mismatched_systems_are_refused():
    _, ds = make_ssp.variables(STRING)
    _, br = make_ssp.variables(BITROCK)
    with pytest.raises(make_ssp.SystemError_, match="is in"):
        make_ssp.check_connection(ds, "F_drive", br, "T_drive", "string", "bit")
    with pytest.raises(make_ssp.SystemError_, match="not an output"):
        make_ssp.check_connection(ds, "Fz", br, "z", "string", "bit")
    with pytest.raises(make_ssp.SystemError_, match="Boolean"):
        make_ssp.check_connection(br, "held_rotation", ds, "TOB", "bit", "string")


def test_too_stiff_or_bad_strings_are_refused_at_initialization():
    s = Slave(STRING, "stiff")
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(build=1, n_elements=10000, dt=1e-3)
    with pytest.raises(FMICallException):
        s.fmu.exitInitializationMode()
    # Still in initialization mode: a sound value lets it start.
    s.set(n_elements=100)
    s.fmu.exitInitializationMode()
    with pytest.raises(FMICallException):
        s.set(n_elements=5)  # fixed after initialization
    t = Slave(STRING, "bad")
    with pytest.raises(FMICallException):
        t.set(pipe_od=-1.0)


def test_drill_string_state_restores_bitwise():
    rows, s, b = gauss_seidel(1e-3, 100, {"build": 1, "n_elements": 20})
    st = s.fmu.getFMUstate()
    ser = s.fmu.serializeFMUstate(st)
    vr = s.vr(KIN)
    s.fmu.doStep(currentCommunicationPoint=0.1, communicationStepSize=0.05)
    first = s.fmu.getReal(vr)
    s.fmu.setFMUstate(st)
    s.fmu.doStep(currentCommunicationPoint=0.1, communicationStepSize=0.05)
    assert s.fmu.getReal(vr) == first
    st2 = s.fmu.deSerializeFMUstate(ser)
    s.fmu.setFMUstate(st2)
    s.fmu.doStep(currentCommunicationPoint=0.1, communicationStepSize=0.05)
    assert s.fmu.getReal(vr) == first
    bad = bytearray(ser)
    bad[len(bad) // 2] ^= 0xFF
    with pytest.raises(FMICallException):
        s.fmu.deSerializeFMUstate(bytes(bad))


def test_string_keeps_a_bit_at_rest_held_against_stale_loads():
    """BitRock's stick contract through the FMU: a bit at rest whose drive lies within the
    static range stays at rest even when the loads handed over are a moving bit's (what a
    Jacobi master hands over one step late); beyond the range it is released."""
    s = Slave(STRING, "stale")
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(start=1, omega0=0.0, v0=0.0, w0=0.0, x0=0.0)
    s.fmu.exitInitializationMode()
    s.set(TOB=3000.0, held_rotation=False, held_axial=True, Fz=0.0,
          T_static_min=-500.0, T_static_max=3000.0, F_static_min=-1e5, F_static_max=1e5)
    for i in range(50):
        s.fmu.doStep(currentCommunicationPoint=i * 2e-4, communicationStepSize=2e-4)
    assert s.get("omega", "theta") == [0.0, 0.0]
    # The top drive turns: past T_static_max / k_t the bit is released within the step.
    s.set(omega0=40 * math.pi / 30, T_static_max=50.0)
    s.fmu.doStep(currentCommunicationPoint=0.01, communicationStepSize=0.1)
    assert s.get("omega")[0] > 0.0
