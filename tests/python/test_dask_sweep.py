"""scripts/dask_sweep.py (the sweep through DBTD.fmu on Dask) against the native
`dbtd sweep`: the same cases give the same table (every summary column but wall_seconds
within 1e-9 relative, whirl equal, failures in the same cases), and a sweep resumes.

Runs a LocalCluster of two worker processes on the loopback interface. Needs
target/release/dbtd (`cargo build --release --bin dbtd`), target/fmu/DBTD.fmu and
dask[distributed] (tests/python/requirements.txt, installed by scripts/test-all.sh): without
it the module fails to import, a red test rather than a skip. A runaway case (literal
equations, 40 r/min, 15 s, ~25 s) checks that failures are recorded alike."""

import csv
import json
import math
import os
import shutil
import subprocess
import sys

import dask.distributed  # noqa: F401  (the script below runs on it: missing is a failure)
import pytest

from conftest import DBTD, ROOT, target_dir

SCRIPT = ROOT / "scripts" / "dask_sweep.py"
# Two models, two speeds, and a parameter whose second value fails validation: 8 cases,
# 4 of them failing.
AXES = ["--model", "dbtd,rgd", "--rpm", "40,80", "--vary", "zeta_p=1,-1",
        "--set", "regen_order=8", "--duration", "4"]
SUMMARY = ["mean_rop_m_per_h", "mean_rpm", "steady_depth_mm", "mean_depth_mm",
           "stick_fraction", "ssi", "ssfi", "ssfi_printed", "lvii", "contact_events",
           "f_torsional_hz", "f_axial_hz", "f_lateral_hz", "whirl_turns", "max_lateral_mm",
           "steps"]


def native(args, out):
    exe = target_dir() / "release" / "dbtd"
    if not exe.exists():
        pytest.fail(f"{exe} is missing: run `cargo build --release --bin dbtd` first")
    subprocess.run([str(exe), "sweep", *args, "--out", str(out), "-q", "--jobs", "2"],
                   check=True, timeout=300)


def dask(args, out):
    r = subprocess.run([sys.executable, str(SCRIPT), *args, "--out", str(out), "--fmu",
                        str(DBTD), "--workers", "2"], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-4000:]
    return r.stderr


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    keys = [k for k in rows[0] if k in ("model", "rpm", "rop", "wob") or
            k not in SUMMARY + ["whirl", "wall_seconds", "error"]]
    return keys, {tuple(r[k] for k in keys): r for r in rows}


def assert_same(a_path, b_path):
    ka, a = table(a_path)
    kb, b = table(b_path)
    assert ka == kb
    assert sorted(a) == sorted(b), "different cases"
    for key, ra in a.items():
        rb = b[key]
        assert (ra["error"] == "") == (rb["error"] == ""), (key, ra["error"], rb["error"])
        if ra["error"]:
            assert all(rb[c] == "" for c in SUMMARY), key
            continue
        assert ra["whirl"] == rb["whirl"], key
        for c in SUMMARY:
            x, y = float(ra[c]), float(rb[c])
            assert math.isclose(x, y, rel_tol=1e-9, abs_tol=1e-300), (key, c, x, y)
        assert float(rb["wall_seconds"]) > 0


@pytest.fixture(scope="module")
def native_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("native") / "map.csv"
    native(AXES, out)
    return out


def test_dask_table_equals_native(native_table, tmp_path):
    out = tmp_path / "map.csv"
    log = dask(AXES, out)
    assert "8 cases run (4 failed), 0 already" in log, log[-2000:]
    assert_same(native_table, out)
    # The header is the native one, and the JSON beside it has the same rows.
    assert out.read_text().splitlines()[0] == native_table.read_text().splitlines()[0]
    ja = json.loads(native_table.with_suffix(".json").read_text())
    jb = json.loads(out.with_suffix(".json").read_text())
    assert len(ja) == len(jb) == 8
    assert sorted(ja[0]) == sorted(jb[0])
    assert sum(r["error"] is not None for r in jb) == 4


def test_dask_resumes_a_native_table(native_table, tmp_path):
    """A CSV holding three of the cases (written by the native sweep) is completed with
    the other five, and a second run finds nothing to do."""
    out = tmp_path / "map.csv"
    lines = native_table.read_text().splitlines()
    out.write_text("\n".join(lines[:4]) + "\n")
    log = dask(AXES, out)
    assert "5 cases run" in log and "3 already in" in log, log[-2000:]
    assert_same(native_table, out)
    log = dask(AXES, out)
    assert "0 cases run (0 failed), 8 already in" in log, log[-2000:]
    assert len(out.read_text().splitlines()) == 9


def test_other_columns_are_refused(native_table, tmp_path):
    out = tmp_path / "map.csv"
    shutil.copy(native_table, out)
    r = subprocess.run([sys.executable, str(SCRIPT), "--rpm", "40", "--duration", "1",
                        "--out", str(out), "--fmu", str(DBTD)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode != 0 and "other columns" in r.stderr


def test_runaway_case_is_recorded(tmp_path):
    args = ["--model", "dbtd", "--rpm", "40", "--vary", "zeta_p=0", "--duration", "15"]
    native(args, tmp_path / "n.csv")
    log = dask(args, tmp_path / "d.csv")
    assert "1 cases run (1 failed)" in log
    assert_same(tmp_path / "n.csv", tmp_path / "d.csv")
