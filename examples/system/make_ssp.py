"""Writes the SSP 1.0 system DrillBit.ssp: DrillString.fmu and BitRock.fmu connected as the
coupling contract says (docs/system.md), from the FMUs' own descriptions.

    python examples/system/make_ssp.py [--fmu-dir target/fmu] [--out examples/system/DrillBit.ssp]
        [--elements 1] [--sections] [--set string.NAME=VALUE ...] [--stop 20] [--step 2e-4]

Every connection is checked against both descriptions (the start is an output, the end an
input, same type and unit) and a mismatch stops the script with a message. The bit's input
start values are bound to the string's initial outputs, so that a master that does not
exchange values during initialization still starts the bit where the string is. The
archive holds SystemStructure.ssd and resources/{DrillString,BitRock}.fmu; the .ssd is also
written beside the archive.
"""

import argparse
import pathlib
import sys
import tempfile
import zipfile
from xml.sax.saxutils import quoteattr

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[2]

# (string output, bit input) and (bit output, string input).
STRING_TO_BIT = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega", "F_drive", "T_drive"]
BIT_TO_STRING = ["Fx", "Fy", "Fz", "TOB", "held_rotation", "held_axial",
                 "T_static_min", "T_static_max", "F_static_min", "F_static_max"]
# Values that both FMUs have and must agree on (the bit takes omega0, v0 as the
# parameters of its start mode).
SHARED = ["x0", "y0", "omega0", "v0"]


class SystemError_(Exception):
    pass


def variables(fmu):
    md = read_model_description(str(fmu))
    return md, {v.name: v for v in md.modelVariables}


def check_connection(a_vars, a, b_vars, b, a_name, b_name):
    """Refuses a connection whose causalities, types or units do not match."""
    if a not in a_vars:
        raise SystemError_(f"{a_name} has no variable {a}")
    if b not in b_vars:
        raise SystemError_(f"{b_name} has no variable {b}")
    va, vb = a_vars[a], b_vars[b]
    if va.causality != "output":
        raise SystemError_(f"{a_name}.{a} is a {va.causality}, not an output")
    if vb.causality != "input":
        raise SystemError_(f"{b_name}.{b} is a {vb.causality}, not an input")
    if va.type != vb.type:
        raise SystemError_(f"{a_name}.{a} is {va.type} but {b_name}.{b} is {vb.type}")
    if (va.unit or "") != (vb.unit or ""):
        raise SystemError_(
            f"{a_name}.{a} is in {va.unit or '1'} but {b_name}.{b} is in {vb.unit or '1'}")


def initial_outputs(fmu, params):
    """The string's outputs at the end of initialization, for the bit's start values."""
    md, vs = variables(fmu)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu), tempfile.mkdtemp()),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="probe")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    set_values(s, vs, params)
    s.exitInitializationMode()
    reals = [n for n in STRING_TO_BIT]
    out = dict(zip(reals, s.getReal([vs[n].valueReference for n in reals])))
    s.terminate()
    s.freeInstance()
    return out


def set_values(slave, vs, values):
    for name, value in values.items():
        v = vs[name]
        if v.type == "Real":
            slave.setReal([v.valueReference], [float(value)])
        elif v.type == "Integer":
            slave.setInteger([v.valueReference], [int(value)])
        else:
            slave.setBoolean([v.valueReference], [bool(value)])


def typed(v, value):
    if v.type == "Real":
        return f'<ssv:Real value="{float(value)!r}"/>'
    if v.type == "Integer":
        return f'<ssv:Integer value="{int(value)}"/>'
    return f'<ssv:Boolean value="{"true" if value else "false"}"/>'


def connector(v):
    unit = f" unit={quoteattr(v.unit)}" if v.type == "Real" and v.unit else ""
    elem = {"Real": f"<ssc:Real{unit}/>", "Integer": "<ssc:Integer/>",
            "Boolean": "<ssc:Boolean/>"}[v.type]
    return f'        <ssd:Connector name={quoteattr(v.name)} kind="{v.causality}">{elem}</ssd:Connector>'


def component(name, source, vs, names, values):
    lines = [f'    <ssd:Component name="{name}" source="resources/{source}" '
             'type="application/x-fmu-sharedlibrary">', "      <ssd:Connectors>"]
    lines += [connector(vs[n]) for n in names]
    lines.append("      </ssd:Connectors>")
    if values:
        lines += ["      <ssd:ParameterBindings>", "        <ssd:ParameterBinding>",
                  "          <ssd:ParameterValues>",
                  f'            <ssv:ParameterSet version="1.0" name="{name}">',
                  "              <ssv:Parameters>"]
        for n, value in values.items():
            lines.append(f'                <ssv:Parameter name={quoteattr(n)}>{typed(vs[n], value)}'
                         "</ssv:Parameter>")
        lines += ["              </ssv:Parameters>", "            </ssv:ParameterSet>",
                  "          </ssd:ParameterValues>", "        </ssd:ParameterBinding>",
                  "      </ssd:ParameterBindings>"]
    lines.append("    </ssd:Component>")
    return lines


def units(all_vars):
    used = {}
    for md, vs in all_vars:
        for u in md.unitDefinitions:
            used[u.name] = u
    out = ["  <ssd:Units>"]
    for name, u in sorted(used.items()):
        b = u.baseUnit
        attrs = " ".join(f'{k}="{getattr(b, k)}"' for k in ["kg", "m", "s", "rad"]
                         if getattr(b, k, 0))
        factor = f' factor="{b.factor!r}"' if b.factor != 1.0 else ""
        out.append(f'    <ssc:Unit name={quoteattr(name)}><ssc:BaseUnit {attrs}{factor}/></ssc:Unit>')
    out.append("  </ssd:Units>")
    return out


def system_ssd(fmu_dir, string_params, stop, step):
    ds_md, ds = variables(fmu_dir / "DrillString.fmu")
    br_md, br = variables(fmu_dir / "BitRock.fmu")
    for n in STRING_TO_BIT:
        check_connection(ds, n, br, n, "string", "bit")
    for n in BIT_TO_STRING:
        check_connection(br, n, ds, n, "bit", "string")
    for n in string_params:
        if n not in ds or ds[n].causality not in ("parameter", "input"):
            raise SystemError_(f"string has no parameter or input {n}")
    # The bit's parameters that the string also has must agree.
    bit_params = {n: string_params[n] for n in SHARED if n in string_params and n in br}
    init = initial_outputs(fmu_dir / "DrillString.fmu", string_params)
    bit_starts = {n: init[n] for n in STRING_TO_BIT}
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             "<!-- Generated by examples/system/make_ssp.py from the FMUs' descriptions: do not edit. -->",
             '<ssd:SystemStructureDescription version="1.0" name="DrillBit" '
             'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
             'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
             'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
             'xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">',
             '  <ssd:System name="DrillBit" description="DrillString.fmu and BitRock.fmu: the string steps the bit through fmi2DoStep">',
             "    <ssd:Elements>"]
    # The top-drive inputs omega0, v0, w0 are left unconnected: they keep their start values
    # (bound here if given), since fmpy's master refuses an unconnected input connector.
    lines += component("string", "DrillString.fmu", ds, BIT_TO_STRING + STRING_TO_BIT
                       + ["top_torque", "hook_force", "rpm", "stuck"], string_params)
    lines += component("bit", "BitRock.fmu", br, STRING_TO_BIT + BIT_TO_STRING
                       + ["contact_events"], {**bit_params, **bit_starts})
    lines.append("    </ssd:Elements>")
    lines.append("    <ssd:Connections>")
    for n in STRING_TO_BIT:
        lines.append(f'      <ssd:Connection startElement="string" startConnector="{n}" '
                     f'endElement="bit" endConnector="{n}"/>')
    for n in BIT_TO_STRING:
        lines.append(f'      <ssd:Connection startElement="bit" startConnector="{n}" '
                     f'endElement="string" endConnector="{n}"/>')
    lines.append("    </ssd:Connections>")
    lines.append("  </ssd:System>")
    lines += units([(ds_md, ds), (br_md, br)])
    lines.append(f'  <ssd:DefaultExperiment startTime="0" stopTime="{stop!r}">')
    lines.append('    <ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">'
                 '<osp:Algorithm>'
                 f'<osp:FixedStepAlgorithm baseStepSize="{step!r}"/></osp:Algorithm>'
                 "</ssc:Annotation></ssd:Annotations>")
    lines.append("  </ssd:DefaultExperiment>")
    lines.append("</ssd:SystemStructureDescription>")
    return "\n".join(lines) + "\n"


def write_ssp(fmu_dir, out, string_params, stop=20.0, step=2e-4):
    """Writes the archive `out` and the .ssd beside it; returns the .ssd text."""
    ssd = system_ssd(fmu_dir, string_params, stop, step)
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd)
        for f in ["DrillString.fmu", "BitRock.fmu"]:
            z.write(fmu_dir / f, f"resources/{f}")
    (out.parent / (out.stem + ".ssd")).write_text(ssd)
    return ssd


def parse_sets(items):
    params = {}
    for item in items:
        name, _, value = item.partition("=")
        params[name.removeprefix("string.")] = float(value)
    return params


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu-dir", type=pathlib.Path, default=ROOT / "target" / "fmu")
    ap.add_argument("--out", type=pathlib.Path, default=ROOT / "examples" / "system" / "DrillBit.ssp")
    ap.add_argument("--elements", type=int, default=1)
    ap.add_argument("--sections", action="store_true",
                    help="build the string from its sections (4000 m pipe, 200 m collars)")
    ap.add_argument("--set", action="append", default=[], metavar="string.NAME=VALUE")
    ap.add_argument("--stop", type=float, default=20.0)
    ap.add_argument("--step", type=float, default=2e-4)
    a = ap.parse_args()
    params = {"n_elements": a.elements, "build": 1 if a.sections else 0, **parse_sets(a.set)}
    try:
        write_ssp(a.fmu_dir, a.out, params, a.stop, a.step)
    except SystemError_ as e:
        sys.exit(f"make_ssp: {e}")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
