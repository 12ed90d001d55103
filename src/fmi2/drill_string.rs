//! DrillString.fmu: the multi-element string of [`crate::model::drill_string`] behind the
//! seam ([`super::seam::FmuModel`]), with its variable table.
//!
//! Inputs: the top drive (`omega0`, `v0`, `w0`, as DBTD.fmu) and BitRock.fmu's outputs
//! (`Fx Fy Fz TOB held_rotation held_axial`). Outputs: the bit's kinematics and the drive
//! at the bit (BitRock.fmu's inputs), the top torque and hook force. The kinematics have no
//! direct feedthrough (they are state), so the loop string -> bit -> string is broken here:
//! a master that steps this FMU first and BitRock.fmu second with this FMU's new outputs
//! (Gauss-Seidel) runs the coupling contract's recommended scheme.

use super::instance::{Outcome, Refusal};
use super::seam::{Capabilities, Constructor, FmuKind, FmuModel, StepFailure, StepNotes, refuse};
use super::variables::{
    OutputTable, RPM_UNIT, ScalarType, Variable, input, input_starts, parameter, top_drive_inputs,
};
use crate::model::Kinematics;
use crate::model::drill_string::{
    AxialDrive, BitLoads, Build, DrillString, Lumped, MAX_ELEMENTS, Section, Start, StaticRanges,
    StringConfig,
};
use crate::model::num::Num;
use crate::model::persist::decode_payload;
use crate::model::{Params, StartMode, steady_drilling};
use serde::{Deserialize, Serialize};

/// Input numbers.
pub mod ds_in {
    /// Top-drive speed, rad/s.
    pub const OMEGA0: usize = 0;
    /// Hook speed, m/s.
    pub const V0: usize = 1;
    /// Weight on bit W0, N.
    pub const W0: usize = 2;
    /// Bit loads Fx, Fy, Fz, TOB: inputs 3..7.
    pub const LOADS: usize = 3;
    /// Rotation held (Boolean).
    pub const HELD_ROTATION: usize = 7;
    /// Axial motion held (Boolean).
    pub const HELD_AXIAL: usize = 8;
    /// Static ranges T_static_min, T_static_max, F_static_min, F_static_max: inputs 9..13.
    pub const RANGES: usize = 9;
    /// Number of inputs.
    pub const COUNT: usize = 13;
}

// `top_drive_inputs` declares these three at value references 0, 1, 2.
const _: () = assert!(ds_in::OMEGA0 == 0 && ds_in::V0 == 1 && ds_in::W0 == 2);

/// One parameter of DrillString.fmu.
struct Param {
    name: &'static str,
    ty: ScalarType,
    unit: &'static str,
    default: f64,
    min: f64,
    max: f64,
    description: &'static str,
}

const SECTION_FIELDS: [(&str, &str, &str); 10] = [
    ("length", "m", "length (0 leaves the section out)"),
    ("od", "m", "outer diameter"),
    ("id", "m", "inner diameter"),
    ("young", "Pa", "Young's modulus"),
    ("shear", "Pa", "shear modulus"),
    ("density", "kg/m3", "density"),
    (
        "tau_axial",
        "s",
        "axial material damping: Kelvin-Voigt retardation time (damper = tau k)",
    ),
    (
        "tau_torsional",
        "s",
        "torsional material damping: Kelvin-Voigt retardation time",
    ),
    (
        "mud_axial",
        "N.s/m2",
        "axial viscous damping against the borehole per metre",
    ),
    (
        "mud_torsional",
        "N.s/rad",
        "torsional viscous damping against the borehole per metre",
    ),
];

/// Sections of the table: name prefix and default (drill pipe, heavy-weight, collars).
fn default_sections() -> [(&'static str, Section); 3] {
    [
        ("pipe", Section::drill_pipe(4000.0)),
        ("hwdp", Section::heavy_weight(0.0)),
        ("collars", Section::collars(200.0)),
    ]
}

fn section_values(s: &Section) -> [f64; 10] {
    [
        s.length,
        s.od,
        s.id,
        s.young,
        s.shear,
        s.density,
        s.tau_axial,
        s.tau_torsional,
        s.mud_axial,
        s.mud_torsional,
    ]
}

/// Index of the first section parameter.
const SECTIONS_AT: usize = 8;
/// Index of the first parameter after the sections.
#[cfg(test)]
const AFTER_SECTIONS: usize = SECTIONS_AT + 30;

fn params_table() -> Vec<Param> {
    let d = Params::default();
    let (_, fz0, tb0) = steady_drilling(&d);
    let big = 1e30;
    let real = |name, unit, default, min, description| Param {
        name,
        ty: ScalarType::Real,
        unit,
        default,
        min,
        max: big,
        description,
    };
    let mut t = vec![
        Param {
            name: "n_elements",
            ty: ScalarType::Integer,
            unit: "1",
            default: 1.0,
            min: 1.0,
            max: MAX_ELEMENTS as f64,
            description: "number of lumped elements between the top drive and the bit",
        },
        Param {
            name: "build",
            ty: ScalarType::Integer,
            unit: "1",
            default: 0.0,
            min: 0.0,
            max: 1.0,
            description: "0: split the lumped values m, j, k_a, k_t, c_a, c_t into n_elements; 1: build from the sections",
        },
        real("m", "kg", d.m, 0.0, "lumped: equivalent mass"),
        real(
            "j",
            "kg.m2",
            d.j,
            0.0,
            "lumped: equivalent moment of inertia",
        ),
        real(
            "k_a",
            "N/m",
            d.k_a,
            0.0,
            "lumped: equivalent axial stiffness",
        ),
        real(
            "k_t",
            "N.m/rad",
            d.k_t,
            0.0,
            "lumped: equivalent torsional stiffness",
        ),
        real(
            "c_a",
            "N.s/m",
            d.c_a,
            0.0,
            "lumped: equivalent axial damping (relative to the hook)",
        ),
        real(
            "c_t",
            "N.m.s/rad",
            d.c_t,
            0.0,
            "lumped: equivalent torsional damping (relative to the top drive)",
        ),
    ];
    for (i, (prefix, sec)) in default_sections().iter().enumerate() {
        let values = section_values(sec);
        for (k, (field, unit, desc)) in SECTION_FIELDS.iter().enumerate() {
            let name: &'static str = Box::leak(format!("{prefix}_{field}").into_boxed_str());
            let description: &'static str =
                Box::leak(format!("section {} ({prefix}): {desc}", i + 1).into_boxed_str());
            t.push(real(name, unit, values[k], 0.0, description));
        }
    }
    t.extend([
        real("bit_mass", "kg", 0.0, 0.0, "mass added at the bit node"),
        real(
            "bit_inertia",
            "kg.m2",
            0.0,
            0.0,
            "moment of inertia added at the bit node",
        ),
        real("k_b", "N/m", d.k_b, 0.0, "lateral stiffness at the bit node"),
        real("c_b", "N.s/m", d.c_b, 0.0, "lateral damping at the bit node"),
        real(
            "m_b",
            "kg",
            d.m,
            0.0,
            "mass of the bit's lateral motion (the BHA's lateral mode; 0: the bit node's mass)",
        ),
        real("dt", "s", d.dt, 0.0, "internal time step (split further as the stiffest element needs)"),
        Param {
            name: "start",
            ty: ScalarType::Integer,
            unit: "1",
            default: 0.0,
            min: 0.0,
            max: 1.0,
            description: "0: steady drilling at the initial inputs with the bit loads fz0, tb0; 1: at rest, springs relaxed",
        },
        Param {
            ty: ScalarType::Real,
            min: -big,
            ..real(
                "fz0",
                "N",
                fz0,
                0.0,
                "rock's axial force on the bit in steady drilling (initial stretch; used with steady_loads = 1)",
            )
        },
        Param {
            min: -big,
            ..real(
                "tb0",
                "N.m",
                tb0,
                0.0,
                "rock's torque on the bit in steady drilling (initial twist; used with steady_loads = 1)",
            )
        },
        Param {
            min: -big,
            ..real("x0", "m", d.x0, 0.0, "initial lateral offset of the bit")
        },
        Param {
            min: -big,
            ..real("y0", "m", d.y0, 0.0, "initial lateral offset of the bit")
        },
        Param {
            name: "axial_drive",
            ty: ScalarType::Integer,
            unit: "1",
            default: 0.0,
            min: 0.0,
            max: 1.0,
            description: "0: the hook moves at v0 (imposed ROP), W0 acts at the bit; 1: the hook load is held (imposed WOB), the hook follows the top node and the bit carries W0 in steady drilling, v0 is then only the nodes' speed of a steady start",
        },
        Param {
            min: -dbtd_kick_max(),
            max: dbtd_kick_max(),
            ..real(
                "omega_kick",
                "rad/s",
                d.omega_kick,
                0.0,
                "start perturbation of the bit node's speed, added to omega0 at a steady start (as DBTD.fmu)",
            )
        },
        Param {
            name: "steady_loads",
            ty: ScalarType::Integer,
            unit: "1",
            default: 0.0,
            min: 0.0,
            max: 1.0,
            description: "bit loads of the steady start: 0: the paper's bit-rock law (BitRock.fmu's defaults) at the initial omega0, v0; 1: fz0, tb0",
        },
    ]);
    t
}

/// Largest start kick accepted, rad/s (the core's bound).
fn dbtd_kick_max() -> f64 {
    crate::model::params::MAX_OMEGA_KICK
}

fn table() -> &'static [Param] {
    static T: std::sync::OnceLock<Vec<Param>> = std::sync::OnceLock::new();
    T.get_or_init(params_table)
}

fn index(name: &str) -> usize {
    table()
        .iter()
        .position(|p| p.name == name)
        .expect("parameter in table")
}

/// The variable table of DrillString.fmu.
pub fn variables() -> Vec<Variable> {
    use ds_in::*;
    let d = Params::default();
    let (_, fz0, tb0) = steady_drilling(&d);
    let real = ScalarType::Real;
    let mut v = Vec::from(top_drive_inputs(
        "hook speed (down)",
        "weight on bit W0, a constant force down at the bit",
    ));
    v.extend([
        input(
            LOADS,
            "Fx",
            real,
            0.0,
            "N",
            None,
            "lateral force of the bit on the rock (BitRock.fmu Fx)",
        ),
        input(
            LOADS + 1,
            "Fy",
            real,
            0.0,
            "N",
            None,
            "lateral force of the bit on the rock (BitRock.fmu Fy)",
        ),
        input(
            LOADS + 2,
            "Fz",
            real,
            fz0,
            "N",
            Some("kN"),
            "axial force of the bit on the rock (BitRock.fmu Fz)",
        ),
        input(
            LOADS + 3,
            "TOB",
            real,
            tb0,
            "N.m",
            None,
            "torque of the bit on the rock (BitRock.fmu TOB)",
        ),
        input(
            HELD_ROTATION,
            "held_rotation",
            ScalarType::Boolean,
            0.0,
            "1",
            None,
            "the rock holds the bit's rotation (BitRock.fmu held_rotation)",
        ),
        input(
            HELD_AXIAL,
            "held_axial",
            ScalarType::Boolean,
            0.0,
            "1",
            None,
            "the rock holds the bit's axial motion (BitRock.fmu held_axial)",
        ),
    ]);
    let r = default_ranges();
    for (k, (name, unit, desc)) in [
        (
            "T_static_min",
            "N.m",
            "least torque the rock holds at zero bit speed (BitRock.fmu T_static_min)",
        ),
        (
            "T_static_max",
            "N.m",
            "largest torque the rock holds at zero bit speed (BitRock.fmu T_static_max)",
        ),
        (
            "F_static_min",
            "N",
            "least axial force the rock holds at zero axial speed (BitRock.fmu F_static_min)",
        ),
        (
            "F_static_max",
            "N",
            "largest axial force the rock holds at zero axial speed (BitRock.fmu F_static_max)",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        v.push(input(RANGES + k, name, real, r[k], unit, None, desc));
    }
    for (i, p) in table().iter().enumerate() {
        let bounds = (Some(p.min), (p.max < 1e29).then_some(p.max));
        v.push(parameter(
            i,
            p.name,
            p.ty,
            p.default,
            p.unit,
            bounds,
            p.description,
        ));
    }
    v.extend(outputs().variables());
    v
}

/// What the outputs are read from: the string's bit node and its loads.
pub struct View {
    /// Kinematics of the bit node.
    pub bit: Kinematics,
    /// Axial force (down) and torque of the string on the bit, N and N m.
    pub drive: (f64, f64),
    /// Torque the string takes from the top drive, N m.
    pub top_torque: f64,
    /// Force of the string on the hook, N.
    pub hook_force: f64,
    /// Sub-steps per internal step.
    pub substeps: u32,
}

/// The outputs, each with its getter.
pub fn outputs() -> &'static OutputTable<View> {
    use ds_in::*;
    static T: std::sync::OnceLock<OutputTable<View>> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let real = ScalarType::Real;
        let mut o = OutputTable::<View>::new();
        o.add(
            "x",
            real,
            "m",
            "lateral position of the bit (BitRock.fmu x)",
            &[],
            |v| v.bit.x,
        );
        o.add(
            "y",
            real,
            "m",
            "lateral position of the bit (BitRock.fmu y)",
            &[],
            |v| v.bit.y,
        );
        o.add(
            "z",
            real,
            "m",
            "axial position of the bit, down (BitRock.fmu z)",
            &[],
            |v| v.bit.z,
        );
        o.add(
            "theta",
            real,
            "rad",
            "rotation angle of the bit (BitRock.fmu theta)",
            &[],
            |v| v.bit.theta,
        );
        o.add("vx", real, "m/s", "lateral velocity of the bit", &[], |v| {
            v.bit.vx
        });
        o.add("vy", real, "m/s", "lateral velocity of the bit", &[], |v| {
            v.bit.vy
        });
        o.add("vz", real, "m/s", "axial velocity of the bit", &[], |v| {
            v.bit.vz
        });
        o.add(
            "omega",
            real,
            "rad/s",
            "angular velocity of the bit",
            &[],
            |v| v.bit.omega,
        )
        .display_unit = Some(RPM_UNIT);
        o.add(
            "F_drive",
            real,
            "N",
            "axial force of the string on the bit, down, W0 included (BitRock.fmu F_drive)",
            &[V0, W0],
            |v| v.drive.0,
        );
        o.add(
            "T_drive",
            real,
            "N.m",
            "torque of the string on the bit (BitRock.fmu T_drive)",
            &[OMEGA0],
            |v| v.drive.1,
        );
        o.add(
            "top_torque",
            real,
            "N.m",
            "torque the string takes from the top drive",
            &[OMEGA0],
            |v| v.top_torque,
        );
        o.add(
            "hook_force",
            real,
            "N",
            "force of the string on the hook, down",
            &[V0],
            |v| v.hook_force,
        );
        o.add("rpm", real, RPM_UNIT, "bit speed", &[], |v| {
            v.bit.omega * 30.0 / std::f64::consts::PI
        });
        o.add(
            "stuck",
            ScalarType::Boolean,
            "1",
            "the bit's rotation is at rest",
            &[],
            |v| (v.bit.omega == 0.0) as u8 as f64,
        );
        o.add(
            "substeps",
            ScalarType::Integer,
            "1",
            "sub-steps per internal step that the stiffest element needs",
            &[],
            |v| v.substeps as f64,
        );
        o
    })
}

/// BitRock.fmu's static ranges in steady drilling with its defaults (the start values of
/// the range inputs, as `Fz` and `TOB` start at its steady loads).
fn default_ranges() -> [f64; 4] {
    static R: std::sync::OnceLock<[f64; 4]> = std::sync::OnceLock::new();
    *R.get_or_init(|| {
        let l = crate::model::Model::new(Params::default())
            .expect("the default parameters are valid")
            .loads();
        [
            l.torque_range[0],
            l.torque_range[1],
            l.force_range[0],
            l.force_range[1],
        ]
    })
}

/// The string's configuration from parameter values and the nominal inputs.
fn config(p: &[f64], nominal: [f64; 3]) -> StringConfig {
    let at = |name: &str| p[index(name)];
    let build = if at("build") == 0.0 {
        Build::Lumped(Lumped {
            m: at("m"),
            j: at("j"),
            k_a: at("k_a"),
            k_t: at("k_t"),
            c_a: at("c_a"),
            c_t: at("c_t"),
        })
    } else {
        Build::Sections(
            (0..3)
                .map(|s| {
                    let f = |k: usize| p[SECTIONS_AT + 10 * s + k];
                    Section {
                        length: f(0),
                        od: f(1),
                        id: f(2),
                        young: f(3),
                        shear: f(4),
                        density: f(5),
                        tau_axial: f(6),
                        tau_torsional: f(7),
                        mud_axial: f(8),
                        mud_torsional: f(9),
                    }
                })
                .filter(|s| s.length != 0.0)
                .collect(),
        )
    };
    let start = if at("start") == 0.0 && nominal[0] > 0.0 {
        StartMode::Steady
    } else {
        StartMode::Rest
    };
    let (fz0, tb0) = if at("steady_loads") == 0.0 {
        // What DBTD.fmu and BitRock.fmu start from at these inputs.
        let (_, fz, tb) = steady_drilling(&Params {
            omega0: nominal[0],
            v0: nominal[1],
            w0: nominal[2],
            ..Params::default()
        });
        (fz, tb)
    } else {
        (at("fz0"), at("tb0"))
    };
    StringConfig {
        n_elements: at("n_elements") as u32,
        build,
        bit_mass: at("bit_mass"),
        bit_inertia: at("bit_inertia"),
        k_lateral: at("k_b"),
        c_lateral: at("c_b"),
        lateral_mass: at("m_b"),
        dt: at("dt"),
        axial_drive: if at("axial_drive") == 1.0 {
            AxialDrive::HookLoad
        } else {
            AxialDrive::HookSpeed
        },
        start: Start {
            mode: start,
            omega0: nominal[0],
            v0: nominal[1],
            w0: nominal[2],
            fz0,
            tb0,
            x0: at("x0"),
            y0: at("y0"),
            omega_kick: at("omega_kick"),
        },
    }
}

/// The model behind DrillString.fmu.
#[derive(Clone, Debug)]
pub struct DrillStringSim {
    /// Parameter values by table index.
    params: Vec<f64>,
    /// Current inputs.
    inputs: [f64; ds_in::COUNT],
    /// The string, from fmi2ExitInitializationMode on.
    string: Option<DrillString>,
    /// String built from the current parameters for the outputs of initialization mode.
    provisional: Option<DrillString>,
}

/// Serialized form: the wrapper's values and the core's own versioned, checksummed
/// snapshot of the string.
#[derive(Serialize, Deserialize)]
struct Saved {
    params: Vec<f64>,
    inputs: Vec<f64>,
    core: Option<Vec<u8>>,
}

impl DrillStringSim {
    fn new() -> DrillStringSim {
        let inputs = input_starts(FmuKind::DrillString.variables());
        DrillStringSim {
            params: table().iter().map(|p| p.default).collect(),
            inputs,
            string: None,
            provisional: None,
        }
    }

    fn build(&self) -> Outcome<DrillString> {
        let c = config(
            &self.params,
            [self.inputs[0], self.inputs[1], self.inputs[2]],
        );
        DrillString::new(c).map_err(refuse)
    }

    fn loads(&self) -> BitLoads {
        let l = &self.inputs[ds_in::LOADS..];
        BitLoads {
            fx: l[0],
            fy: l[1],
            fz: l[2],
            tb: l[3],
            held_rotation: self.inputs[ds_in::HELD_ROTATION] != 0.0,
            held_axial: self.inputs[ds_in::HELD_AXIAL] != 0.0,
            ranges: Some(StaticRanges {
                torque: [l[6], l[7]],
                force: [l[8], l[9]],
            }),
        }
    }

    fn restore(bytes: &[u8]) -> Result<Box<dyn FmuModel>, String> {
        let s: Saved = decode_payload(bytes).map_err(|e| e.to_string())?;
        if s.params.len() != table().len() {
            return Err("wrong number of drill-string parameters in state".into());
        }
        let inputs: [f64; ds_in::COUNT] = s
            .inputs
            .as_slice()
            .try_into()
            .map_err(|_| "wrong number of inputs in state".to_string())?;
        if !s.params.iter().chain(&inputs).all(|x| x.is_finite()) {
            return Err("non-finite value in state".into());
        }
        let string = match s.core {
            Some(bytes) => Some(DrillString::load_state(&bytes).map_err(|e| e.to_string())?),
            None => None,
        };
        Ok(Box::new(DrillStringSim {
            params: s.params,
            inputs,
            string,
            provisional: None,
        }))
    }
}

impl FmuModel for DrillStringSim {
    fn kind(&self) -> FmuKind {
        FmuKind::DrillString
    }

    fn boxed_clone(&self) -> Box<dyn FmuModel> {
        Box::new(self.clone())
    }

    fn input(&self, i: usize) -> f64 {
        self.inputs[i]
    }

    fn set_inputs(&mut self, values: &[(usize, f64)]) -> Outcome<()> {
        let mut u = self.inputs;
        for &(i, x) in values {
            u[i] = x;
        }
        if let Some(s) = &mut self.string {
            s.set_inputs(u[0], u[1], u[2]).map_err(refuse)?;
        } else if values.iter().any(|&(i, _)| i < ds_in::LOADS) {
            self.provisional = None;
        }
        self.inputs = u;
        Ok(())
    }

    fn parameter(&self, i: usize) -> f64 {
        self.params[i]
    }

    fn set_parameters(&mut self, values: &[(usize, f64)]) -> Outcome<()> {
        let mut p = self.params.clone();
        for &(i, x) in values {
            let info = &table()[i];
            if info.ty == ScalarType::Integer && x.fract() != 0.0 {
                return Err(Refusal::error(format!(
                    "parameter {} = {} must be a whole number",
                    info.name,
                    Num(x)
                )));
            }
            if x < info.min || x > info.max {
                return Err(Refusal::error(format!(
                    "parameter {} = {} must lie in [{}, {}]",
                    info.name,
                    Num(x),
                    Num(info.min),
                    Num(info.max)
                )));
            }
            p[i] = x;
        }
        self.params = p;
        self.provisional = None;
        Ok(())
    }

    fn initialize(&mut self, start_time: f64) -> Outcome<()> {
        let mut s = match self.provisional.take() {
            Some(s) => s,
            None => self.build()?,
        };
        s.set_start_time(start_time).map_err(refuse)?;
        s.set_inputs(self.inputs[0], self.inputs[1], self.inputs[2])
            .map_err(refuse)?;
        self.string = Some(s);
        Ok(())
    }

    fn initialized(&self) -> bool {
        self.string.is_some()
    }

    fn outputs(&mut self) -> Outcome<Vec<f64>> {
        if self.string.is_none() && self.provisional.is_none() {
            self.provisional = Some(self.build()?);
        }
        let s = self
            .string
            .as_ref()
            .or(self.provisional.as_ref())
            .expect("a string was just ensured");
        let view = View {
            bit: s.bit(),
            drive: s.bit_drive(),
            top_torque: s.top_torque(),
            hook_force: s.hook_force(),
            substeps: s.substeps(),
        };
        Ok(outputs().values(&view))
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<StepNotes, StepFailure> {
        let end = t + h;
        let loads = self.loads();
        let s = self.string.as_mut().expect("initialized in step complete");
        let before = s.bit().omega == 0.0;
        s.advance_to(end, &loads).map_err(|e| StepFailure::Failed {
            time: s.time(),
            message: e.to_string(),
        })?;
        let after = s.bit().omega == 0.0;
        Ok(StepNotes {
            stick: (before != after).then(|| {
                format!(
                    "t = {end} s: bit rotation {}",
                    if after { "at rest" } else { "moving" }
                )
            }),
            contact: None,
        })
    }

    fn save(&self) -> Vec<u8> {
        let saved = Saved {
            params: self.params.clone(),
            inputs: self.inputs.to_vec(),
            core: self.string.as_ref().map(|s| s.save_state()),
        };
        postcard::to_stdvec(&saved).expect("drill-string state always serializes")
    }
}

/// DrillString.fmu's entry in the seam's table.
pub const CONSTRUCTOR: Constructor = Constructor {
    kind: FmuKind::DrillString,
    model_identifier: "DrillString",
    summary: "Drill string of lumped axial-torsional elements between the top drive and BitRock.fmu",
    tag: 3,
    variables,
    new: || Box::new(DrillStringSim::new()),
    restore: DrillStringSim::restore,
    capabilities: Capabilities {
        can_interpolate_inputs: false,
        default_stop_time: 10.0,
        default_step: 2e-4,
    },
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn section_parameters_sit_where_the_config_reads_them() {
        let t = table();
        assert_eq!(t[SECTIONS_AT].name, "pipe_length");
        assert_eq!(t[SECTIONS_AT + 10].name, "hwdp_length");
        assert_eq!(t[AFTER_SECTIONS].name, "bit_mass");
        assert_eq!(t[SECTIONS_AT + 25].name, "collars_density");
    }

    /// The steady start carries the bit loads of the nominal inputs, as DBTD.fmu's does:
    /// at 20 r/min the depth of cut, and so the initial twist, differ from 40 r/min's.
    #[test]
    fn steady_start_follows_the_nominal_inputs() {
        let p = Params {
            omega0: 20.0 * crate::model::RPM,
            ..Params::default()
        };
        let (_, fz, tb) = steady_drilling(&p);
        let defaults: Vec<f64> = table().iter().map(|p| p.default).collect();
        let c = config(&defaults, [p.omega0, p.v0, p.w0]);
        assert_eq!((c.start.fz0, c.start.tb0), (fz, tb));
        let mut given = defaults.clone();
        given[index("steady_loads")] = 1.0;
        given[index("tb0")] = 1234.0;
        assert_eq!(config(&given, [p.omega0, p.v0, p.w0]).start.tb0, 1234.0);
    }
}
