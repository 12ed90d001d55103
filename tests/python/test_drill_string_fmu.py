"""DrillString.fmu gets what the other two FMUs get: misuse refused without a crash, FMU
states that restore bitwise (also into a fresh instance, also after a failed step), foreign
states refused, and bad input in a system reported through the engine."""

import math
import pathlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from conftest import (BITROCK, ERR, FMU_DIR, ROOT, assert_bad_values_refused,
                      assert_call_order_enforced, assert_restore_reproduces,
                      assert_state_moves_to, assert_states_refused, run_rows, serialized)

STRING = FMU_DIR / "DrillString.fmu"
KIN = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega", "F_drive", "T_drive", "top_torque"]
# Loads of a bit drilling steadily (BitRock.fmu's start values of the string's inputs).
LOADS = dict(Fz=4.5e4, TOB=3.0e3, held_rotation=False, held_axial=False)


@pytest.fixture
def string(slave_factory):
    def make(name="string", **params):
        s = slave_factory(STRING, name)
        s.init(**params)
        s.set(**LOADS)
        return s

    return make


def _run(s, n, h=1e-3):
    return run_rows(s, KIN, n, h)


def test_wrong_call_order(slave_factory):
    s = slave_factory(STRING)
    assert_call_order_enforced(s, n_elements=5)
    assert all(math.isfinite(v) for v in s.reals(KIN))


def test_bad_values_and_references(slave_factory):
    s = slave_factory(STRING)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    assert_bad_values_refused(s, "pipe_length", "TOB", "F_drive")
    with pytest.raises(ERR):
        s.set(n_elements=0)
    with pytest.raises(ERR):
        s.set(axial_drive=5)
    s.set(build=1, pipe_id=0.2)  # wider than the pipe: refused at exit, naming the value
    with pytest.raises(ERR):
        s.fmu.exitInitializationMode()
    s.set(pipe_id=0.1086)
    s.fmu.exitInitializationMode()
    with pytest.raises(ERR):
        s.set(n_elements=3)  # fixed parameter after initialization
    for h in (-1e-3, 0.0, math.nan):
        with pytest.raises(ERR):
            s.fmu.doStep(0.0, h)
    with pytest.raises(ERR):
        s.fmu.doStep(0.5, 1e-3)  # not where the last step ended
    with pytest.raises(ERR):
        s.fmu.setRealInputDerivatives(s.vr(["omega0"]), [1], [1.0])  # canInterpolateInputs=false
    with pytest.raises(ERR):
        s.fmu.getDirectionalDerivative(s.vr(["T_drive"]), s.vr(["omega0"]), [1.0])
    s.set(**LOADS, omega0=3.0)  # inputs may change
    s.step(1e-3)
    assert all(math.isfinite(v) for v in s.reals(KIN))


def test_get_set_state_reproduces_bitwise(string):
    s = string(build=1, n_elements=20)
    _run(s, 200)
    assert_restore_reproduces(s, KIN, 300)


def test_serialize_into_a_fresh_instance_reproduces_bitwise(string, slave_factory):
    s = string("a", build=1, n_elements=20)
    _run(s, 200)
    assert_state_moves_to(s, slave_factory(STRING, "b"), KIN, 300)


def test_foreign_and_damaged_states_are_refused(string, slave_factory):
    s = string(n_elements=3)
    _run(s, 10)
    bit = slave_factory(BITROCK, "bit")
    bit.init()
    own = serialized(s)
    assert_states_refused(s, KIN, (serialized(bit), own[:-1], own + b"\0",
                                   own[:20] + bytes([own[20] ^ 1]) + own[21:]))


def test_a_failed_step_is_discarded_and_the_saved_state_restores(string):
    """A bit load that makes the string non-finite (an axial or torsional one hardly can:
    the stick contract bounds it by the static range, and a speed that would change sign
    stops at zero): the step returns fmi2Discard; a state saved before restores the run."""
    # A bit on the axis with a vanishing lateral mass: any lateral load overflows it.
    params = dict(n_elements=4, m_b=1e-300, x0=0.0, y0=0.0)
    s, ref = string("s", **params), string("ref", **params)
    _run(s, 50)
    _run(ref, 50)
    state = s.fmu.getFMUstate()
    t0 = s.t
    s.set(Fx=1.0)
    with pytest.raises(ERR, match="discard"):
        s.fmu.doStep(t0, 1e-3)
    assert t0 <= s.fmu.getRealStatus(2) < t0 + 1e-3  # fmi2LastSuccessfulTime: where it stopped
    s.fmu.setFMUstate(state)
    s.set(Fx=0.0)
    s.t = t0
    assert np.array_equal(_run(s, 100), _run(ref, 100))


ENGINE_CASE = """
import sys, zipfile
sys.path.insert(0, {examples!r})
import engines, make_ssp
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
log_output_level(CosimLogLevel.WARNING)
ssd = make_ssp.write_ssp(engines.FMU_DIR, {ssp!r}, {params!r}, stop=1.0)
edit = {edit!r}
if edit:
    # make_ssp probes the string and refuses a bad one itself: edit the bound value in the
    # archive instead, as a user of the SSP could.
    bad = ssd.replace(*edit)
    assert bad != ssd
    with zipfile.ZipFile({ssp!r}) as z:
        files = {{n: z.read(n) for n in z.namelist()}}
    files["SystemStructure.ssd"] = bad.encode()
    with zipfile.ZipFile({ssp!r}, "w") as z:
        for n, data in files.items():
            z.writestr(n, data)
ex = CosimExecution.from_ssp_file({ssp!r}, step_size=200000)
ok = ex.simulate_until(10**8)
print("RESULT", "ok" if ok else "stopped", ex.status().current_time, flush=True)
"""


def engine_case(tmp_path, name, params, edit=None):
    """Runs the system in libcosim in a child process; returns (exit code, output)."""
    code = ENGINE_CASE.format(examples=str(ROOT / "examples" / "system"),
                              ssp=str(tmp_path / f"{name}.ssp"), params=params, edit=edit)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    return r.returncode, r.stdout + r.stderr


def test_bad_input_is_reported_through_the_engine(tmp_path):
    """In libcosim: a bit centre out of BitRock's range fails the first step and the
    execution stops at the last good time; a string too stiff for its step is refused when
    libcosim first reads it. Each names the cause in the engine's log."""
    rc, out = engine_case(tmp_path, "offcentre", {"n_elements": 1, "build": 0, "x0": 0.06})
    assert "more than half the bit radius" in out, out
    assert "RESULT stopped 0" in out, out
    rc, out = engine_case(tmp_path, "stiff", {"build": 1, "n_elements": 100, "dt": 1e-3},
                          ('<ssv:Integer value="100"/>', '<ssv:Integer value="10000"/>'))
    assert "the stiffest drill-string element needs steps of" in out, out
    # libcosim does not catch its own model error here: it ends the process.
    assert "RESULT ok" not in out and rc != 0, out
