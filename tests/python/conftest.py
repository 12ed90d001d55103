"""Shared helpers for the FMU tests: where the archives are, and a small name-based wrapper
around fmpy's FMU2Slave. The FMUs are built by `cargo run --release -q -p fmu -- --no-run`
into target/fmu/ (or $DBTD_FMU_DIR)."""

import math
import os
import pathlib
import shutil
import tempfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[2]

# Every temporary folder of this session (ours, fmpy's, the sweep script's and its
# workers') goes under one private folder, so that the check at the end sees only this
# session's leftovers whatever else runs on the machine.
SESSION_TMP = pathlib.Path(tempfile.mkdtemp(prefix="dbtd-pytest-"))
os.environ["TMPDIR"] = str(SESSION_TMP)
tempfile.tempdir = str(SESSION_TMP)
FMU_DIR = pathlib.Path(os.environ.get("DBTD_FMU_DIR", ROOT / "target" / "fmu"))
DBTD = FMU_DIR / "DBTD.fmu"
BITROCK = FMU_DIR / "BitRock.fmu"


def target_dir():
    d = os.environ.get("CARGO_TARGET_DIR")
    return pathlib.Path(d) if d else ROOT / "target"


def packager_binary():
    """The packager, which also runs the core natively (`--native-summary`)."""
    p = target_dir() / "release" / "fmu"
    if not p.exists():
        pytest.fail(f"{p} is missing: run `cargo run --release -p fmu -- --no-run` first")
    return p


@pytest.fixture(scope="session", autouse=True)
def _fmus_exist():
    for f in (DBTD, BITROCK):
        if not f.exists():
            pytest.fail(f"{f} is missing: run `cargo run --release -q -p fmu -- --no-run` first")


_extracted = {}


def unzipped(path):
    key = str(path)
    if key not in _extracted:
        _extracted[key] = extract(str(path), tempfile.mkdtemp(prefix="dbtd-fmu-"))
    return _extracted[key]


@pytest.fixture(scope="session", autouse=True)
def _remove_extracted():
    yield
    for d in _extracted.values():
        shutil.rmtree(d, ignore_errors=True)
    _extracted.clear()


def pytest_sessionfinish(session, exitstatus):
    """Fails the run if an extracted FMU folder is left behind, then removes the
    session's temporary folder."""
    left = sorted(p.name for p in SESSION_TMP.glob("dbtd-fmu-*"))
    if left:
        print(f"\nleft in the temporary directory: {left}")
        session.exitstatus = 1
    shutil.rmtree(SESSION_TMP, ignore_errors=True)


class Slave:
    """An FMU2Slave addressed by variable names."""

    def __init__(self, path, name="test"):
        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzipped(path),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.messages = []
        self.fmu.instantiate(loggingOn=False)
        self.t = 0.0

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def set(self, **values):
        for name, value in values.items():
            v = self.vars[name]
            if v.type == "Real":
                self.fmu.setReal(self.vr([name]), [float(value)])
            elif v.type == "Integer":
                self.fmu.setInteger(self.vr([name]), [int(value)])
            else:
                self.fmu.setBoolean(self.vr([name]), [bool(value)])

    def get(self, *names):
        out = []
        for n in names:
            v = self.vars[n]
            if v.type == "Real":
                out.append(self.fmu.getReal(self.vr([n]))[0])
            elif v.type == "Integer":
                out.append(self.fmu.getInteger(self.vr([n]))[0])
            else:
                out.append(bool(self.fmu.getBoolean(self.vr([n]))[0]))
        return out

    def reals(self, names):
        return self.fmu.getReal(self.vr(names))

    def init(self, start=0.0, **params):
        self.fmu.setupExperiment(startTime=start)
        self.fmu.enterInitializationMode()
        self.set(**params)
        self.fmu.exitInitializationMode()
        self.t = start

    def step(self, h):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()


@pytest.fixture
def slave_factory():
    made = []

    def make(path, name="test"):
        s = Slave(path, name)
        made.append(s)
        return s

    yield make
    for s in made:
        try:
            s.close()
        except Exception:
            pass


def dominant_frequency(signal, dt):
    """Largest peak of the amplitude spectrum (mean removed), refined by a parabola: the
    same definition as the core's indices."""
    x = np.asarray(signal, dtype=float)
    n = len(x)
    mag = np.abs(np.fft.rfft(x - x.mean()))
    k = int(np.argmax(mag[1:]) + 1)
    shift = 0.0
    if 1 < k < len(mag) - 1:
        a, b, c = mag[k - 1], mag[k], mag[k + 1]
        den = a - 2 * b + c
        if den < 0:
            shift = min(max(0.5 * (a - c) / den, -0.5), 0.5)
    return (k + shift) / (n * dt)


def ssi(omega, dt, omega0):
    """Stick-slip index (Eq. 17): mean over torsional cycles of (max - min) / (2 omega0)."""
    f = dominant_frequency(omega, dt)
    per = int(round(1.0 / (f * dt)))
    n = len(omega) // per
    spans = [np.ptp(omega[i * per:(i + 1) * per]) for i in range(n)]
    return float(np.mean(spans)) / (2 * omega0)


# Checks every FMU's tests share (test_misuse.py, test_state.py, test_drill_string_fmu.py).

ERR = FMICallException


def run_rows(s, names, n, h=1e-3):
    """Steps `s` n times by h; the values of `names` after each step, one row a step."""
    rows = []
    for _ in range(n):
        s.step(h)
        rows.append(s.reals(names))
    return np.array(rows)


def serialized(s):
    """The serialized FMU state of `s` now."""
    st = s.fmu.getFMUstate()
    data = s.fmu.serializeFMUstate(st)
    s.fmu.freeFMUstate(st)
    return data


def assert_call_order_enforced(s, **params_after_reset):
    """A fresh instance `s` refuses calls out of order (before, during and after a run)
    and runs again after fmi2Reset, initialized with `params_after_reset`."""
    with pytest.raises(ERR):
        s.fmu.doStep(0.0, 1e-3)  # before initialization
    with pytest.raises(ERR):
        s.fmu.exitInitializationMode()
    with pytest.raises(ERR):
        s.fmu.terminate()
    s.init()
    with pytest.raises(ERR):
        s.fmu.setupExperiment(startTime=0.0)
    with pytest.raises(ERR):
        s.fmu.enterInitializationMode()
    s.step(1e-3)
    s.fmu.terminate()
    with pytest.raises(ERR):
        s.fmu.doStep(s.t, 1e-3)
    s.fmu.reset()  # back to instantiated: a new run works
    s.init(**params_after_reset)
    s.step(1e-3)


def assert_bad_values_refused(s, parameter, inp, output):
    """In initialization mode, `s` refuses an unknown value reference, a Real `parameter`
    set through fmi2SetInteger, NaN for the input `inp`, infinity for `parameter` and any
    value for the `output`."""
    with pytest.raises(ERR):
        s.fmu.setReal([999999], [1.0])  # unknown value reference
    with pytest.raises(ERR):
        s.fmu.setInteger(s.vr([parameter]), [1])  # Real through SetInteger
    with pytest.raises(ERR):
        s.fmu.setReal(s.vr([inp]), [math.nan])
    with pytest.raises(ERR):
        s.fmu.setReal(s.vr([parameter]), [math.inf])
    with pytest.raises(ERR):
        s.fmu.setReal(s.vr([output]), [1.0])


def assert_restore_reproduces(s, names, n):
    """Saves the state of `s`, runs n steps, restores and runs them again: bitwise equal."""
    state = s.fmu.getFMUstate()
    t0 = s.t
    a = run_rows(s, names, n)
    s.fmu.setFMUstate(state)
    s.t = t0
    b = run_rows(s, names, n)
    s.fmu.freeFMUstate(state)
    assert np.array_equal(a, b)


def assert_state_moves_to(s, fresh, names, n):
    """The serialized state of `s`, read into `fresh` (an instance of the same FMU never
    initialized: the state carries the phase), runs the next n steps bitwise as `s` does."""
    data = serialized(s)
    t0 = s.t
    a = run_rows(s, names, n)
    st = fresh.fmu.deSerializeFMUstate(data)
    fresh.fmu.setFMUstate(st)
    fresh.fmu.freeFMUstate(st)
    fresh.t = t0
    assert np.array_equal(a, run_rows(fresh, names, n))


def assert_states_refused(s, names, bad_states):
    """Each of `bad_states` (bytes) is refused by `s`, which stays as it was and steps on."""
    before = s.reals(names)
    for bad in bad_states:
        with pytest.raises(ERR):
            s.fmu.deSerializeFMUstate(bytes(bad))
    assert s.reals(names) == before
    s.step(1e-3)
