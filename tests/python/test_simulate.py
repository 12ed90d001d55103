"""DBTD.fmu through fmpy.simulate_fmu, against the core run natively, and at two
communication steps."""

import json
import subprocess

import numpy as np
from fmpy import simulate_fmu

from conftest import DBTD, packager_binary, slave_factory  # noqa: F401
from coupling import run_dbtd, summary

OUT = ["z", "theta", "omega", "WOB", "TOB", "stuck", "contact_events", "d_l[1]"]


def test_simulate_with_a_top_drive_speed_ramp():
    rpm = np.pi / 30
    dtype = [("time", float), ("omega0", float), ("v0", float), ("w0", float)]
    kw = dict(fmi_type="CoSimulation", start_time=0.0, stop_time=2.0, output_interval=1e-3, output=OUT,
              start_values={"lateral_cutting": False})
    ramp = np.array([(0.0, 40 * rpm, 0.005, 5e4), (1.0, 40 * rpm, 0.005, 5e4), (2.0, 60 * rpm, 0.005, 5e4)], dtype=dtype)
    flat = np.array([(0.0, 40 * rpm, 0.005, 5e4), (2.0, 40 * rpm, 0.005, 5e4)], dtype=dtype)
    r = simulate_fmu(str(DBTD), input=ramp, validate=True, **kw)
    c = simulate_fmu(str(DBTD), input=flat, **kw)
    assert len(r) == 2001
    for name in OUT:
        assert np.all(np.isfinite(r[name].astype(float))), name
    # Identical until the ramp starts, then the faster top drive turns the bit further.
    assert np.array_equal(r["theta"][:1001], c["theta"][:1001])
    assert r["theta"][-1] - c["theta"][-1] > 0.2


def test_one_and_two_millisecond_steps_are_bitwise_equal():
    kw = dict(fmi_type="CoSimulation", start_time=0.0, stop_time=3.0, output=OUT)
    a = simulate_fmu(str(DBTD), output_interval=1e-3, **kw)
    b = simulate_fmu(str(DBTD), output_interval=2e-3, **kw)
    assert len(a) == 3001 and len(b) == 1501
    for name in OUT:
        assert np.array_equal(a[name][::2], b[name]), name


def test_matches_the_native_core_run(tmp_path, slave_factory):
    """The same case through DBTD.fmu, read at every internal step, and natively
    (dbtd::run::simulate, via the packager's --native-summary): same mean ROP, bit speed
    and stick fraction."""
    T = 8.0
    settings = {"lateral_cutting": 0}
    out = tmp_path / "native.json"
    subprocess.run([str(packager_binary()), "--native-summary", str(out), "--duration", str(T),
                    "--set", "lateral_cutting=0"], check=True, timeout=300)
    native = json.loads(out.read_text())
    d = slave_factory(DBTD)
    d.init(**settings)
    # The native stuck fraction counts every internal step: read the FMU at dt.
    h = float(d.vars["dt"].start)
    s = summary(run_dbtd(d, h, T), native["window_start_s"], float(d.vars["omega0"].start))
    assert native["steps"] == round(T / float(d.vars["dt"].start))
    assert abs(s["rop"] - native["mean_rop_m_per_h"]) <= 1e-9 * abs(native["mean_rop_m_per_h"])
    assert abs(s["rpm"] - native["mean_rpm"]) <= 1e-9 * abs(native["mean_rpm"])
    assert abs(s["stick"] - native["stick_fraction"]) <= 1e-12
    assert abs(s["ssi"] - native["ssi"]) <= 0.02 * native["ssi"]
