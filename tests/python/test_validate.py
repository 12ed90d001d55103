"""The three archives pass fmpy's validation and fmutool's checks, and carry what they should."""

import subprocess
import sys
import zipfile
import pathlib

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from conftest import BITROCK, DBTD, FMU_DIR, ROOT

STRING = FMU_DIR / "DrillString.fmu"


@pytest.mark.parametrize("path", [DBTD, BITROCK, STRING], ids=["DBTD", "BitRock", "DrillString"])
def test_validate_fmu_reports_no_problem(path):
    assert validate_fmu(str(path)) == []


@pytest.mark.parametrize("path", [DBTD, BITROCK, STRING], ids=["DBTD", "BitRock", "DrillString"])
def test_fmutool_check(path):
    fmutool = pathlib.Path(sys.executable).parent / "fmutool"
    r = subprocess.run([str(fmutool), "-input", str(path), "-check"], capture_output=True, text=True, timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "No semantic error" in out, out
    assert "ERROR" not in out, out


@pytest.mark.parametrize("path", [DBTD, BITROCK, STRING], ids=["DBTD", "BitRock", "DrillString"])
def test_archive_layout(path):
    md = read_model_description(str(path))
    ident = md.coSimulation.modelIdentifier
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        assert {"modelDescription.xml", f"binaries/linux64/{ident}.so", "documentation/index.html"} <= names
        assert any(n.startswith("documentation/licenses/") for n in names)
        for info in z.infolist():
            assert info.compress_type in (zipfile.ZIP_DEFLATED, zipfile.ZIP_STORED)
            assert "\\" not in info.filename
        html = z.read("documentation/index.html").decode()
        assert md.guid in html
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not cs.canBeInstantiatedOnlyOncePerProcess


def test_committed_root_description_is_dbtds():
    committed = read_model_description(str(ROOT / "modelDescription.xml"))
    packaged = read_model_description(str(DBTD))
    assert committed.guid == packaged.guid
    assert [(v.name, v.valueReference, v.causality, v.start) for v in committed.modelVariables] == [
        (v.name, v.valueReference, v.causality, v.start) for v in packaged.modelVariables
    ]


def test_display_units_declared():
    md = read_model_description(str(DBTD))
    units = {u.name: {d.name for d in u.displayUnits} for u in md.unitDefinitions}
    assert "rev/min" in units["rad/s"] and "m/h" in units["m/s"] and "kN" in units["N"]
    ins = {v.name: v for v in md.modelVariables if v.causality == "input"}
    assert (ins["omega0"].displayUnit, ins["v0"].displayUnit, ins["w0"].displayUnit) == ("rev/min", "m/h", "kN")
