"""FMU states: copy, restore, serialize and deserialize reproduce the run bitwise; foreign
or altered states are refused and leave the instance as it was."""

import numpy as np
import pytest

from conftest import (BITROCK, DBTD, ERR, assert_restore_reproduces, assert_state_moves_to,
                      assert_states_refused, run_rows, serialized)

NAMES = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega", "WOB", "TOB", "d_l[1]", "d_a[2]"]


@pytest.mark.parametrize("settings", [{}, {"model": 1}], ids=["dbtd", "rgd"])
def test_get_set_state_reproduces_bitwise(slave_factory, settings):
    s = slave_factory(DBTD)
    s.init(**settings)
    run_rows(s, NAMES, 300)
    assert_restore_reproduces(s, NAMES, 400)


def test_serialize_into_a_fresh_instance_reproduces_bitwise(slave_factory):
    s = slave_factory(DBTD, "a")
    s.init()
    run_rows(s, NAMES, 500)
    assert_state_moves_to(s, slave_factory(DBTD, "b"), NAMES, 400)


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
    data = serialized(s)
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
    run_rows(d, NAMES, 50)
    good = serialized(d)
    br = slave_factory(BITROCK, "b")
    br.init()
    foreign = serialized(br)
    corrupt = bytearray(good)
    corrupt[len(corrupt) // 2] ^= 0x40
    assert_states_refused(
        d, NAMES, (foreign, corrupt, good[:-7], good[:40], b"", b"\0" * 100, good + b"x"))
    run_rows(d, NAMES, 10)  # still usable
    with pytest.raises(ERR):
        br.fmu.deSerializeFMUstate(good)
