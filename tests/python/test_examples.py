"""The coupling examples (examples/python/string_bitrock.py, examples/c/string_bitrock.c):
they run, show stick-slip with a multi-element string, and reproduce DBTD.fmu with one
element. (tests/python/test_coupling.py holds the example to DBTD.fmu's statistics.)"""

import re
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from conftest import BITROCK, DBTD, ROOT
from coupling import run_dbtd

sys.path.insert(0, str(ROOT / "examples" / "python"))
import string_bitrock as example  # noqa: E402

C_FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O2"]


def test_the_examples_string_is_dbtds(slave_factory):
    d = slave_factory(DBTD)
    for name, value in example.PAPER_STRING.items():
        assert float(d.vars[name].start) == value, name


def test_multi_element_string_sticks_and_holds_the_bit_at_zero():
    """The example's default case: five elements, 25 r/min, 30 s at 1 ms."""
    s = example.run_string(BITROCK, example.PAPER_STRING, 1e-3, 30.0, elements=5,
                           bitrock_params={"omega0": 25 * (np.pi / 30)})
    summary = example.summary(s, 5.0)
    assert summary["min_rpm"] >= 0.0, summary          # the stop logic: never backwards
    assert 0.005 < summary["held_fraction"] < 0.9, summary  # stick-slip, held at zero
    assert summary["max_rpm"] > 50.0, summary           # and the slip phase overshoots
    assert summary["rpm"] == pytest.approx(25.0, rel=0.05), summary
    assert summary["rop_m_per_h"] == pytest.approx(18.0, rel=0.1), summary
    held = s[:, 4] == 1.0
    assert np.all(s[held, 3] == 0.0)


def test_python_example_command_prints_and_writes_csv(tmp_path):
    csv = tmp_path / "string.csv"
    r = subprocess.run(
        [sys.executable, str(ROOT / "examples/python/string_bitrock.py"), "--fmu", str(BITROCK),
         "--elements", "3", "--duration", "2", "--csv", str(csv)],
        capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "mean ROP" in r.stdout and "rotation held" in r.stdout, r.stdout
    lines = csv.read_text().splitlines()
    assert lines[0] == ",".join(example.COLUMNS)
    assert len(lines) == 1 + 2001


@pytest.fixture(scope="module")
def c_example(tmp_path_factory):
    cc = shutil.which("gcc")
    if cc is None:
        pytest.fail("gcc is needed to build examples/c/string_bitrock.c (scripts/test-all.sh installs it)")
    d = tmp_path_factory.mktemp("c-example")
    exe = d / "string_bitrock"
    r = subprocess.run([cc, *C_FLAGS, str(ROOT / "examples/c/string_bitrock.c"), "-o", str(exe), "-ldl", "-lm"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with zipfile.ZipFile(BITROCK) as z:
        z.extractall(d / "BitRock")

    def run(*args):
        r = subprocess.run([str(exe), str(d / "BitRock"), *map(str, args)], capture_output=True, text=True,
                           timeout=300)
        assert r.returncode == 0, r.stdout + r.stderr
        m = re.search(r"final z (\S+) theta (\S+) omega (\S+)", r.stdout)
        held = float(re.search(r"rotation held (\S+)", r.stdout).group(1))
        return [float(v) for v in m.groups()], held, r.stdout
    return run


def test_c_example_with_one_element_at_dt_is_dbtd_bitwise(c_example, slave_factory):
    d = slave_factory(DBTD)
    d.init()
    h = float(d.vars["dt"].start)
    ref = run_dbtd(d, h, 1.5)[-1, 1:4]
    final, _, _ = c_example(1, 1.5, h, "-", 40)  # DBTD's default 40 r/min
    assert final == list(ref)


def test_c_example_gives_the_python_examples_numbers(c_example, tmp_path):
    final, held, out = c_example(5, 3.0, 1e-3, tmp_path / "c.csv", 25)
    py = example.run_string(BITROCK, example.PAPER_STRING, 1e-3, 3.0, elements=5,
                            bitrock_params={"omega0": 25 * (np.pi / 30)})
    np.testing.assert_allclose(final, py[-1, 1:4], rtol=1e-9, atol=1e-12)
    c_rows = np.loadtxt(tmp_path / "c.csv", delimiter=",", skiprows=1)
    assert c_rows.shape == py.shape
    np.testing.assert_allclose(c_rows, py, rtol=1e-8, atol=1e-9)
    assert held == pytest.approx(float(np.mean(py[py[:, 0] >= 0.75 - 1e-9, 4])), abs=1e-4), out
