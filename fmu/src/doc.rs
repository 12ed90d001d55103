//! documentation/index.html of each archive: the variable table and the coupling contract.

use dbtd::fmi2::description::{format_start, xml_escape};
use dbtd::fmi2::variables::{Binding, Causality, FmuKind, NO_WALL_DEPTH};

const COMMON: &str = r#"
<h2>Behaviour</h2>
<ul>
<li>Co-Simulation only; the communication step may vary. Each <code>fmi2DoStep(t, h)</code> must start
where the previous one ended (relative tolerance 1e-9, plus a thousandth of the internal step) and
<code>h</code> must be positive.</li>
<li>Parameters are fixed: they may be set until <code>fmi2ExitInitializationMode</code>, which validates
them and refuses a bad value with a message naming it (the instance stays in initialization mode).</li>
<li>Refused calls (wrong phase, null pointers, unknown value references, non-finite values, a fixed
parameter after initialization) log a message naming the call and the value and return
<code>fmi2Error</code>; they change nothing.</li>
<li>FMU states hold the whole history and can be serialized; a state of another FMU, or altered bytes,
is refused. Restoring a state and stepping gives bitwise the outputs of the original run.</li>
<li>No output is ever NaN or infinite: where a blade meets no wall the lateral depth is reported as
NO_WALL m.</li>
<li>Log categories: logEvents, logStatusWarning, logStatusDiscard, logStatusError, logStatusFatal,
logStatusPending, logAll, logStick (stick and release), logContact (lateral contact events).</li>
</ul>
"#;

const DBTD: &str = r#"
<h2>DBTD.fmu</h2>
<p>The whole drill-bit time-delay model: a lumped drill string (axial, torsional, lateral) driven by the
top drive at speed <code>omega0</code>, the hook at speed <code>v0</code> and the weight <code>w0</code>, on
a bit that cuts the rock with its axial profile and lateral trajectory history. <code>fmi2DoStep</code>
runs the fixed internal step <code>dt</code> up to the next communication point (whole steps and one
partial step for a remainder), so communication steps that are multiples of <code>dt</code> give bitwise
the same results however they are grouped. The input values set at a communication point hold over the
step; with <code>fmi2SetRealInputDerivatives</code> (order 1) an input varies linearly from that point
until its value is set again. The inputs' values at the end of initialization are the nominal inputs of
the start mode (steady drilling by default). A step whose state becomes non-finite returns
<code>fmi2Discard</code>, the model stays at <code>fmi2LastSuccessfulTime</code>, and
<code>fmi2GetBooleanStatus(fmi2Terminated)</code> is true.</p>
"#;

const BITROCK: &str = r#"
<h2>BitRock.fmu and its coupling contract</h2>
<p>The bit-rock interaction with its cutting history, for a drill-string model that owns the bit's
motion. The string model supplies the bit's kinematics (x, y, z, theta, vx, vy, vz, omega: z and theta
positive down and in the sense of rotation) and the axial force <code>F_drive</code> (down) and torque
<code>T_drive</code> that the string applies to the bit; BitRock returns the rock's forces on the bit
(applied to the bit with a minus sign).</p>
<ol>
<li><b>Initialization.</b> The kinematics on the inputs at <code>fmi2ExitInitializationMode</code> are the
bit's initial state: the history is built around (theta, z) for the start mode (steady drilling at
the parameters omega0, v0, or a flat bottom), and become the <i>anchor</i>.</li>
<li><b>Outputs</b> are valid at any time after initialization, for the inputs as they are now: the
interaction at the current kinematics, against the history committed up to the anchor, with the
set-valued stick factors resolved for the current F_drive and T_drive. Every output except
contact_events has direct feedthrough from the inputs (declared in ModelStructure).</li>
<li><b>Stick.</b> When omega = 0 and T_drive lies within [T_static_min, T_static_max], the rotation is
held (<code>held_rotation</code>) and TOB equals T_drive exactly; likewise vz = 0 with F_drive within
[F_static_min, F_static_max] holds the axial motion and Fz equals F_drive. The string model keeps a held
speed at zero over its step.</li>
<li><b>fmi2DoStep(t, h)</b> commits the motion from the anchor to the kinematics on the inputs at the
call (using the interaction at the anchor, which acted during that motion), then makes them the new
anchor and counts lateral contact events. It does not integrate anything.</li>
<li><b>Recommended scheme</b> (the one DBTD.fmu runs internally): at t<sub>n</sub> set the kinematics
k<sub>n</sub> and drive, read the loads, integrate the string over [t<sub>n</sub>, t<sub>n</sub>+h] with
them, set k<sub>n+1</sub>, call <code>fmi2DoStep(t<sub>n</sub>, h)</code>, set the drive at
t<sub>n+1</sub>, read the loads, and so on. With inputs set at the start of a step instead (a Jacobi
master), the history lags one communication step behind the motion.</li>
<li>The motion over one step should turn the bit by less than half a blade spacing.</li>
</ol>
"#;

const DRILL_STRING: &str = r#"<h2>What it is</h2>
<p>A drill string of <code>n_elements</code> lumped axial-torsional elements between the top drive
and the bit, the bottom one also lateral, built from the lumped values of the paper (<code>build = 0</code>,
the default: with one element it is exactly the string of DBTD.fmu) or from three sections
(<code>build = 1</code>: drill pipe, heavy-weight pipe, collars; length, diameters, moduli, density,
damping). Couple it to BitRock.fmu: its outputs <code>x y z theta vx vy vz omega F_drive T_drive</code>
are BitRock's inputs, BitRock's <code>Fx Fy Fz TOB held_rotation held_axial</code> are its inputs.</p>
<ul>
<li>The kinematics have no direct feedthrough, so the loop is broken here: step DrillString.fmu first,
then BitRock.fmu with DrillString's new outputs (Gauss-Seidel), and the pair runs the coupling
contract's scheme. A Jacobi master gives the string the loads one communication step late.</li>
<li>Each internal step <code>dt</code> is split into as many sub-steps as the stiffest element needs
(output <code>substeps</code>); more than 1000 is refused at initialization.</li>
<li>A held bit (<code>held_rotation</code>, <code>held_axial</code>) keeps its speed at zero for the
whole communication step while the string above it moves.</li>
</ul>
"#;

/// The page for `kind`.
pub fn index_html(kind: FmuKind) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\">");
    h.push_str(&format!("<title>{}.fmu</title>", kind.model_identifier()));
    h.push_str("<style>body{font-family:sans-serif;max-width:60em;margin:auto}td,th{border:1px solid #ccc;padding:2px 6px}table{border-collapse:collapse}</style>");
    h.push_str(&format!(
        "</head><body>\n<h1>{}.fmu</h1>\n<p>{}. FMI 2.0 Co-Simulation, GUID <code>{}</code>.</p>\n",
        kind.model_identifier(),
        xml_escape(kind.summary()),
        dbtd::fmi2::guid(kind)
    ));
    h.push_str(match kind {
        FmuKind::Dbtd => DBTD,
        FmuKind::BitRock => BITROCK,
        FmuKind::DrillString => DRILL_STRING,
    });
    h.push_str(&COMMON.replace("NO_WALL", &NO_WALL_DEPTH.to_string()));
    h.push_str("<h2>Variables</h2>\n<table><tr><th>value reference</th><th>name</th><th>type</th><th>causality</th><th>variability</th><th>start</th><th>unit</th><th>feedthrough from</th><th>description</th></tr>\n");
    let vars = kind.variables();
    for v in vars {
        let ft: Vec<&str> = v
            .feedthrough
            .iter()
            .map(|&i| {
                vars.iter()
                    .find(|w| w.causality == Causality::Input && w.binding == Binding::Input(i))
                    .map_or("?", |w| w.name.as_str())
            })
            .collect();
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            v.vr,
            xml_escape(&v.name),
            v.ty.element(),
            v.causality.as_str(),
            v.variability.as_str(),
            v.start.map(|s| format_start(v.ty, s)).unwrap_or_default(),
            v.unit.unwrap_or(""),
            ft.join(", "),
            xml_escape(&v.description)
        ));
    }
    h.push_str("</table>\n</body></html>\n");
    h
}

/// documentation/licenses/LICENSE.txt.
pub fn license_text() -> String {
    format!(
        "dbtd {} (the shared object in binaries/ and these descriptions)\n\
         License: MIT OR Apache-2.0, at your option (SPDX: MIT OR Apache-2.0).\n\
         The binary statically links Rust crates from crates.io under their own MIT and/or\n\
         Apache-2.0 licenses; see the project's Cargo.lock for the list.\n",
        env!("CARGO_PKG_VERSION")
    )
}
