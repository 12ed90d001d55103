"""FMU states: copy, restore, serialize and deserialize reproduce the run bitwise; foreign
or altered states are refused and leave the instance as it was."""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import BITROCK, DBTD

NAMES = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega", "WOB", "TOB", "d_l[1]", "d_a[2]"]


def _run(s, n, h=1e-3):
    rows = []
    for _ in range(n):
        s.step(h)
        rows.append(s.reals(NAMES))
    return np.array(rows)


@pytest.mark.parametrize("settings", [{}, {"model": 1}], ids=["dbtd", "rgd"])
def test_get_set_state_reproduces_bitwise(slave_factory, settings):
    s = slave_factory(DBTD)
    s.init(**settings)
    _run(s, 300)
    state = s.fmu.getFMUstate()
    t0 = s.t
    a = _run(s, 400)
    s.fmu.setFMUstate(state)
    s.t = t0
    b = _run(s, 400)
    assert np.array_equal(a, b)
    s.fmu.freeFMUstate(state)


def test_serialize_into_a_fresh_instance_reproduces_bitwise(slave_factory):
    s = slave_factory(DBTD, "a")
    s.init()
    _run(s, 500)
    state = s.fmu.getFMUstate()
    data = s.fmu.serializeFMUstate(state)
    s.fmu.freeFMUstate(state)
    t0 = s.t
    a = _run(s, 400)

    fresh = slave_factory(DBTD, "b")  # never initialized: the state carries the phase
    st = fresh.fmu.deSerializeFMUstate(data)
    fresh.fmu.setFMUstate(st)
    fresh.fmu.freeFMUstate(st)
    fresh.t = t0
    b = _run(fresh, 400)
    assert np.array_equal(a, b)


def test_bitrock_state_round_trip(slave_factory):
    s = slave_factory(BITROCK)
    s.init()
    om, vz = s.get("omega", "vz")
    kin = s.vr(["theta", "z"])
    th = z = 0.0

    def go(n):
        nonlocal th, z
        out = []
        for _ in range(n):
            th += om * 1e-3
            z += vz * 1e-3
            s.fmu.setReal(kin, [th, z])
            s.step(1e-3)
            out.append(s.reals(["Fz", "TOB", "d_a[1]", "d_l[2]"]))
        return np.array(out)

    go(200)
    data = s.fmu.serializeFMUstate(s.fmu.getFMUstate())
    saved = (th, z, s.t)
    a = go(100)
    st = s.fmu.deSerializeFMUstate(data)
    s.fmu.setFMUstate(st)
    th, z, s.t = saved
    b = go(100)
    assert np.array_equal(a, b)


def test_bad_states_are_refused_and_change_nothing(slave_factory):
    d = slave_factory(DBTD, "d")
    d.init()
    _run(d, 50)
    good = d.fmu.serializeFMUstate(d.fmu.getFMUstate())
    br = slave_factory(BITROCK, "b")
    br.init()
    foreign = br.fmu.serializeFMUstate(br.fmu.getFMUstate())
    before = d.reals(NAMES)
    corrupt = bytearray(good)
    corrupt[len(corrupt) // 2] ^= 0x40
    for bad in (foreign, bytes(corrupt), good[:-7], good[:40], b"", b"\0" * 100, good + b"x"):
        with pytest.raises(FMICallException):
            d.fmu.deSerializeFMUstate(bytes(bad))
    assert d.reals(NAMES) == before
    _run(d, 10)  # still usable
    with pytest.raises(FMICallException):
        br.fmu.deSerializeFMUstate(good)
