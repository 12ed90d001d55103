"""BitRock.fmu coupled to a one-element lumped string written in Python (coupling.py)
reproduces DBTD.fmu, which runs the same string and interaction internally.

Settings: lateral_cutting = 0 (DBTD axial profile, lateral forces from axial cutting only)
for the statistical comparison, since the full lateral model makes trajectories at different
step sizes diverge chaotically; the exact comparison at h = dt uses the full model."""

import numpy as np
import pytest

from conftest import DBTD
from coupling import run_coupled, run_dbtd, string_params, summary

SETTINGS = {"lateral_cutting": 0}


def test_coupling_at_the_internal_step_is_bitwise_the_core(slave_factory):
    """At h = dt the Python string with BitRock.fmu runs exactly the core's scheme."""
    d = slave_factory(DBTD)
    d.init()
    p = string_params(d)
    h = float(d.vars["dt"].start)
    a = run_dbtd(d, h, 1.5)
    b = run_coupled(p, h, 1.5, {})
    assert np.array_equal(a[:, 1:4], b[:, 1:4])


def test_coupled_bitrock_counts_the_contact_events_of_dbtd(slave_factory):
    """At h = dt the coupled run follows DBTD.fmu bitwise (above), so BitRock.fmu must count
    the same lateral contact events, sample by sample: a blade enters contact above
    1 micrometre of depth and stays in until its depth falls to zero (the hysteresis of
    the core's stepper, docs/model.md). Full lateral model, 20 s at 40 r/min."""
    d = slave_factory(DBTD)
    d.init()
    p = string_params(d)
    h = float(d.vars["dt"].start)
    every = 250  # 50 ms
    ev_dbtd, ev_bitrock = [], []
    a = run_dbtd(d, h, 20.0, sample_every=every, events=ev_dbtd)
    b = run_coupled(p, h, 20.0, {}, sample_every=every, events=ev_bitrock)
    assert np.array_equal(a[:, 1:4], b[:, 1:4]), "the coupled run left DBTD.fmu's trajectory"
    assert ev_dbtd[-1] > 100, ev_dbtd[-1]
    first = next((i for i, (x, y) in enumerate(zip(ev_dbtd, ev_bitrock)) if x != y), None)
    assert first is None, (
        f"at t = {first * every * h:.2f} s DBTD.fmu counts {ev_dbtd[first]} contact events, "
        f"BitRock.fmu {ev_bitrock[first]}; at 20 s {ev_dbtd[-1]} and {ev_bitrock[-1]}")


def test_coupling_at_1ms_matches_dbtd_statistics(slave_factory):
    d = slave_factory(DBTD)
    d.init(**SETTINGS)
    p = string_params(d)
    T, h = 20.0, 1e-3
    ref = summary(run_dbtd(d, h, T), 5.0, p["omega0"])
    cpl = summary(run_coupled(p, h, T, SETTINGS), 5.0, p["omega0"])
    assert ref["ssi"] > 0.05, "the case should vibrate for the comparison to mean something"
    for key in ("rop", "rpm", "ssi"):
        assert cpl[key] == pytest.approx(ref[key], rel=0.05), (key, ref, cpl)
    assert abs(cpl["stick"] - ref["stick"]) <= 0.05, (ref, cpl)


def test_coupling_error_shrinks_with_the_step(slave_factory):
    """Distance of the coupled run from DBTD.fmu (sampled every 2 ms over 2 s) at several
    communication steps: small for all, and shrinking to exactly zero as the step goes
    from 1 ms to 0.4 ms to dt = 0.2 ms. (Between 2 ms, 1 ms and 0.5 ms it stays nearly
    flat, at about 5e-5 of the nominal speed: see docs/fmu.md.)"""
    d = slave_factory(DBTD)
    d.init(**SETTINGS)
    p = string_params(d)
    T = 2.0
    ref = run_dbtd(d, 2e-3, T)
    errors = {}
    for h in (2e-3, 1e-3, 5e-4, 4e-4, 2e-4):
        every = int(round(2e-3 / h))
        c = run_coupled(p, h, T, SETTINGS, sample_every=every)
        assert len(c) == len(ref)
        errors[h] = float(np.sqrt(np.mean((c[:, 3] - ref[:, 3]) ** 2)))
    assert all(e < 1e-3 * p["omega0"] for e in errors.values()), errors
    assert errors[1e-3] > errors[4e-4] > errors[2e-4], errors
    assert errors[2e-4] == 0.0, errors
