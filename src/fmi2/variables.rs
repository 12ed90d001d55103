//! The variable tables of the two FMUs: the one source of truth for value references,
//! names, causality, variability, initial, start values, units and feedthrough. The
//! instances dispatch on these tables and the packager writes modelDescription.xml from
//! them ([`super::description`]).
//!
//! Value references: inputs from 0, parameters at 100 + their index in
//! [`PARAMETERS`](crate::model::PARAMETERS), outputs at 1000 + their output index.

use crate::model::{MAX_BLADES, PARAMETERS, ParamKind, Params, steady_drilling};
use std::sync::OnceLock;

/// Which of the two FMUs an instance or a description is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FmuKind {
    /// DBTD.fmu: the whole model (lumped string and bit-rock interaction).
    Dbtd,
    /// BitRock.fmu: the bit-rock interaction alone, for an external string model.
    BitRock,
    /// DrillString.fmu: a multi-element drill string for BitRock.fmu.
    DrillString,
}

/// The FMUs in a fixed order.
pub const FMU_KINDS: [FmuKind; 3] = [FmuKind::Dbtd, FmuKind::BitRock, FmuKind::DrillString];

impl FmuKind {
    /// `modelIdentifier`: names the shared object inside the archive.
    pub fn model_identifier(self) -> &'static str {
        match self {
            FmuKind::Dbtd => "DBTD",
            FmuKind::BitRock => "BitRock",
            FmuKind::DrillString => "DrillString",
        }
    }

    /// One line for the description.
    pub fn summary(self) -> &'static str {
        match self {
            FmuKind::Dbtd => {
                "Drill-bit time-delay model: lumped drill string with bit-rock interaction and history"
            }
            FmuKind::BitRock => {
                "Bit-rock interaction with its cutting history, for an external drill-string model"
            }
            FmuKind::DrillString => {
                "Drill string of lumped axial-torsional elements between the top drive and BitRock.fmu"
            }
        }
    }

    /// Tag stored in serialized FMU states.
    pub(crate) fn tag(self) -> u8 {
        match self {
            FmuKind::Dbtd => 1,
            FmuKind::BitRock => 2,
            FmuKind::DrillString => 3,
        }
    }

    /// The variable table.
    pub fn variables(self) -> &'static [Variable] {
        static DBTD: OnceLock<Vec<Variable>> = OnceLock::new();
        static BITROCK: OnceLock<Vec<Variable>> = OnceLock::new();
        static DRILL_STRING: OnceLock<Vec<Variable>> = OnceLock::new();
        match self {
            FmuKind::Dbtd => DBTD.get_or_init(dbtd_variables),
            FmuKind::BitRock => BITROCK.get_or_init(bitrock_variables),
            FmuKind::DrillString => DRILL_STRING.get_or_init(super::drill_string::variables),
        }
    }

    /// Looks a value reference up.
    pub fn variable(self, vr: u32) -> Option<&'static Variable> {
        let vars = self.variables();
        // Tables are sorted by value reference.
        vars.binary_search_by_key(&vr, |v| v.vr)
            .ok()
            .map(|i| &vars[i])
    }

    /// Number of inputs.
    pub fn input_count(self) -> usize {
        self.variables()
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .count()
    }
}

/// FMI scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalarType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
}

impl ScalarType {
    /// XML element name.
    pub fn element(self) -> &'static str {
        match self {
            ScalarType::Real => "Real",
            ScalarType::Integer => "Integer",
            ScalarType::Boolean => "Boolean",
        }
    }
}

/// FMI causality (only those used).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set before initialization, fixed afterwards.
    Parameter,
    /// Set by the importer at any communication point.
    Input,
    /// Computed by the FMU.
    Output,
}

impl Causality {
    /// XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// FMI variability (only those used).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// Changes only at communication points (Integer and Boolean outputs).
    Discrete,
    /// Real signals.
    Continuous,
}

impl Variability {
    /// XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI initial attribute (only those used; inputs have none).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// The start value is the value.
    Exact,
    /// Computed from the knowns during initialization.
    Calculated,
}

impl Initial {
    /// XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        }
    }
}

/// What a value reference addresses inside an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// Input number i of the FMU.
    Input(usize),
    /// Entry i of [`PARAMETERS`] (DBTD, BitRock) or of the model's own parameter table
    /// (FMUs on the seam).
    Param(usize),
    /// Output number i of the FMU.
    Output(usize),
}

/// One scalar variable.
#[derive(Clone, Debug)]
pub struct Variable {
    /// Value reference.
    pub vr: u32,
    /// Name.
    pub name: String,
    /// Scalar type.
    pub ty: ScalarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Initial (None for inputs).
    pub initial: Option<Initial>,
    /// Start value (Booleans as 0/1), for inputs and parameters.
    pub start: Option<f64>,
    /// Unit (Real only; None for dimensionless).
    pub unit: Option<&'static str>,
    /// Display unit (Real only).
    pub display_unit: Option<&'static str>,
    /// Lower bound.
    pub min: Option<f64>,
    /// Upper bound.
    pub max: Option<f64>,
    /// One line for people.
    pub description: String,
    /// Target inside the instance.
    pub binding: Binding,
    /// For outputs: the inputs (by input number) with direct feedthrough to it.
    pub feedthrough: Vec<usize>,
}

/// One unit definition: name, SI base-unit exponents (kg, m, s, rad), factor, display units
/// (name, factor) with display = factor * value.
pub struct UnitDef {
    /// Unit name as used in the variables.
    pub name: &'static str,
    /// Exponents of kg, m, s, rad.
    pub exponents: [i32; 4],
    /// Factor to the base units.
    pub factor: f64,
    /// Display units: (name, factor).
    pub display: &'static [(&'static str, f64)],
}

/// Revolutions per minute, spelled as Modelica's unit library and importers know it.
pub const RPM_UNIT: &str = "rev/min";

/// The unit of dimensionless Real variables.
pub const DIMENSIONLESS: &str = "1";

/// Every unit the FMUs use.
pub static UNITS: &[UnitDef] = &[
    UnitDef {
        name: DIMENSIONLESS,
        exponents: [0, 0, 0, 0],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "kg",
        exponents: [1, 0, 0, 0],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "kg.m2",
        exponents: [1, 2, 0, 0],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "m",
        exponents: [0, 1, 0, 0],
        factor: 1.0,
        display: &[("mm", 1000.0)],
    },
    UnitDef {
        name: "s",
        exponents: [0, 0, 1, 0],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "rad",
        exponents: [0, 0, 0, 1],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        // Degrees, as Modelica's unit library spells them (the blade angles).
        name: "deg",
        exponents: [0, 0, 0, 1],
        factor: std::f64::consts::PI / 180.0,
        display: &[],
    },
    UnitDef {
        name: "m/s",
        exponents: [0, 1, -1, 0],
        factor: 1.0,
        display: &[("m/h", 3600.0)],
    },
    UnitDef {
        name: "rad/s",
        exponents: [0, 0, -1, 1],
        factor: 1.0,
        display: &[(RPM_UNIT, 30.0 / std::f64::consts::PI)],
    },
    UnitDef {
        name: RPM_UNIT,
        exponents: [0, 0, -1, 1],
        factor: std::f64::consts::PI / 30.0,
        display: &[],
    },
    UnitDef {
        name: "N",
        exponents: [1, 1, -2, 0],
        factor: 1.0,
        display: &[("kN", 1e-3)],
    },
    UnitDef {
        name: "N.m",
        exponents: [1, 2, -2, 0],
        factor: 1.0,
        display: &[("kN.m", 1e-3)],
    },
    UnitDef {
        name: "N/m",
        exponents: [1, 0, -2, 0],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "N.m/rad",
        exponents: [1, 2, -2, -1],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "N.s/m",
        exponents: [1, 0, -1, 0],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "N.m.s/rad",
        exponents: [1, 2, -1, -1],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "kg/m3",
        exponents: [1, -3, 0, 0],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "N.s/m2",
        exponents: [1, -1, -1, 0],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "N.s/rad",
        exponents: [1, 1, -1, -1],
        factor: 1.0,
        display: &[],
    },
    UnitDef {
        name: "Pa",
        exponents: [1, -1, -2, 0],
        factor: 1.0,
        display: &[("MPa", 1e-6)],
    },
];

/// Reported lateral depth where a blade sees no wall (or lateral cutting is off), m: the
/// core's minus infinity, which FMI must not carry.
pub const NO_WALL_DEPTH: f64 = -1.0;

/// Value reference of a parameter.
pub const PARAM_VR_BASE: u32 = 100;
/// Value reference of output 0.
pub const OUTPUT_VR_BASE: u32 = 1000;

/// The unit a variable of type `ty` declares: Reals always have one ("1" when
/// dimensionless); FMI 2.0 gives Integer and Boolean variables none.
fn unit_for(ty: ScalarType, u: &'static str) -> Option<&'static str> {
    (ty == ScalarType::Real).then_some(u)
}

fn parameters(keep: impl Fn(&str) -> bool) -> Vec<Variable> {
    let defaults = Params::default();
    PARAMETERS
        .iter()
        .enumerate()
        .filter(|(_, p)| keep(p.name))
        .map(|(i, p)| {
            let ty = match p.kind {
                ParamKind::Real => ScalarType::Real,
                ParamKind::Integer => ScalarType::Integer,
                ParamKind::Boolean => ScalarType::Boolean,
            };
            // The bounds validate() checks, from the same table entry.
            let (min, max) = match ty {
                ScalarType::Boolean => (None, None),
                _ => p.bound.limits(),
            };
            Variable {
                vr: PARAM_VR_BASE + i as u32,
                name: p.name.to_string(),
                ty,
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                start: Some((p.get)(&defaults)),
                unit: unit_for(ty, p.unit),
                display_unit: None,
                min,
                max,
                description: p.description.to_string(),
                binding: Binding::Param(i),
                feedthrough: Vec::new(),
            }
        })
        .collect()
}

fn input(
    i: usize,
    name: &str,
    start: f64,
    unit: &'static str,
    display: Option<&'static str>,
    desc: &str,
) -> Variable {
    Variable {
        vr: i as u32,
        name: name.to_string(),
        ty: ScalarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: None,
        start: Some(start),
        unit: unit_for(ScalarType::Real, unit),
        display_unit: display,
        min: None,
        max: None,
        description: desc.to_string(),
        binding: Binding::Input(i),
        feedthrough: Vec::new(),
    }
}

/// Accumulates outputs with consecutive output numbers.
struct Outputs(Vec<Variable>);

impl Outputs {
    fn add(
        &mut self,
        name: impl Into<String>,
        ty: ScalarType,
        unit: &'static str,
        desc: impl Into<String>,
        ft: &[usize],
    ) {
        let i = self.0.len();
        let variability = if ty == ScalarType::Real {
            Variability::Continuous
        } else {
            Variability::Discrete
        };
        self.0.push(Variable {
            vr: OUTPUT_VR_BASE + i as u32,
            name: name.into(),
            ty,
            causality: Causality::Output,
            variability,
            initial: Some(Initial::Calculated),
            start: None,
            unit: unit_for(ty, unit),
            display_unit: None,
            min: None,
            max: None,
            description: desc.into(),
            binding: Binding::Output(i),
            feedthrough: ft.to_vec(),
        });
    }

    /// The per-blade depths `d_a[i]`, `d_l[i]`, i = 1..=16: the blade count is a parameter
    /// that may be set until initialization, while an FMI 2.0 description is fixed, so every
    /// slot the core supports is declared; blades beyond `n_blades` read 0 and NO_WALL_DEPTH.
    fn depths(&mut self, ft_axial: &[usize], ft_lateral: &[usize]) {
        for i in 1..=MAX_BLADES {
            self.add(
                format!("d_a[{i}]"),
                ScalarType::Real,
                "m",
                format!("axial depth of cut of blade {i} (0 for blades beyond n_blades)"),
                ft_axial,
            );
        }
        for i in 1..=MAX_BLADES {
            self.add(
                format!("d_l[{i}]"),
                ScalarType::Real,
                "m",
                format!(
                    "lateral depth of cut of blade {i}; {NO_WALL_DEPTH} m where no wall is met"
                ),
                ft_lateral,
            );
        }
    }
}

/// DBTD input numbers.
pub mod dbtd_in {
    /// Top-drive speed, rad/s.
    pub const OMEGA0: usize = 0;
    /// Hook speed, m/s.
    pub const V0: usize = 1;
    /// Weight on bit W0, N.
    pub const W0: usize = 2;
}

/// The parameters that DBTD.fmu carries as inputs instead.
pub const DBTD_INPUT_PARAMS: [&str; 3] = ["omega0", "v0", "w0"];

fn dbtd_variables() -> Vec<Variable> {
    use ScalarType::*;
    use dbtd_in::*;
    let d = Params::default();
    let mut vars = vec![
        input(
            OMEGA0,
            "omega0",
            d.omega0,
            "rad/s",
            Some(RPM_UNIT),
            "top-drive speed",
        ),
        input(
            V0,
            "v0",
            d.v0,
            "m/s",
            Some("m/h"),
            "hook speed (down), imposed when axial_drive = 0; not used when axial_drive = 1",
        ),
        input(
            W0,
            "w0",
            d.w0,
            "N",
            Some("kN"),
            "weight W0: the string's static weight at the start when axial_drive = 0 (imposed ROP), the weight held on the bit when axial_drive = 1 (imposed WOB)",
        ),
    ];
    vars.extend(parameters(|n| !DBTD_INPUT_PARAMS.contains(&n)));
    let mut o = Outputs(Vec::new());
    for (name, unit, desc) in [
        ("x", "m", "lateral position of the bit centre along x"),
        ("y", "m", "lateral position of the bit centre along y"),
        ("z", "m", "axial position of the bit (down)"),
        ("theta", "rad", "rotation angle of the bit (unwrapped)"),
        ("vx", "m/s", "lateral velocity of the bit centre along x"),
        ("vy", "m/s", "lateral velocity of the bit centre along y"),
        (
            "vz",
            "m/s",
            "axial velocity of the bit (rate of penetration)",
        ),
        ("omega", "rad/s", "angular velocity of the bit"),
    ] {
        o.add(name, Real, unit, desc, &[]);
    }
    o.add(
        "rpm",
        Real,
        RPM_UNIT,
        "bit speed in revolutions per minute (omega)",
        &[],
    );
    let all = [OMEGA0, V0, W0];
    o.add(
        "Fx",
        Real,
        "N",
        "lateral force of the bit on the rock along x",
        &all,
    );
    o.add(
        "Fy",
        Real,
        "N",
        "lateral force of the bit on the rock along y",
        &all,
    );
    o.add(
        "WOB",
        Real,
        "N",
        "weight on bit taken by the rock, F_z",
        &[V0, W0],
    );
    o.add(
        "TOB",
        Real,
        "N.m",
        "torque of the rock on the bit, T_b",
        &all,
    );
    o.add(
        "top_torque",
        Real,
        "N.m",
        "torque of the string at the top drive",
        &[OMEGA0],
    );
    o.add(
        "string_force",
        Real,
        "N",
        "axial force of the string's spring and damper on the bit",
        &[V0],
    );
    o.depths(&[], &[]);
    o.add(
        "stuck",
        Boolean,
        "1",
        "the rotation of the bit is stuck (omega = 0)",
        &[],
    );
    o.add(
        "stuck_axial",
        Boolean,
        "1",
        "the axial motion of the bit is stuck (vz = 0)",
        &[],
    );
    o.add(
        "contact_events",
        Integer,
        "1",
        "lateral contact events so far (saturates at 2^31-1)",
        &[],
    );
    o.add(
        "blades_in_contact",
        Integer,
        "1",
        "blades in lateral contact now",
        &[],
    );
    vars.extend(o.0);
    vars
}

/// BitRock input numbers.
pub mod bitrock_in {
    /// x, y, z, theta, vx, vy, vz, omega: inputs 0..8.
    pub const KIN: usize = 0;
    /// Applied axial force of the string on the bit (down), N.
    pub const F_DRIVE: usize = 8;
    /// Applied torque of the string on the bit, N m.
    pub const T_DRIVE: usize = 9;
}

/// The parameters of the string, which BitRock.fmu does not have.
pub const STRING_PARAMS: [&str; 14] = [
    "m",
    "j",
    "k_a",
    "k_b",
    "k_t",
    "c_a",
    "c_b",
    "c_t",
    "dt",
    "x0",
    "y0",
    "w0",
    "axial_drive",
    "omega_kick",
];

fn bitrock_variables() -> Vec<Variable> {
    use ScalarType::*;
    use bitrock_in::*;
    let d = Params::default();
    let (_, fz, tb) = steady_drilling(&d);
    let kin = [
        ("x", 0.0, "m", "lateral position of the bit centre along x"),
        ("y", 0.0, "m", "lateral position of the bit centre along y"),
        ("z", 0.0, "m", "axial position of the bit (down)"),
        ("theta", 0.0, "rad", "rotation angle of the bit (unwrapped)"),
        (
            "vx",
            0.0,
            "m/s",
            "lateral velocity of the bit centre along x",
        ),
        (
            "vy",
            0.0,
            "m/s",
            "lateral velocity of the bit centre along y",
        ),
        ("vz", d.v0, "m/s", "axial velocity of the bit (down)"),
        ("omega", d.omega0, "rad/s", "angular velocity of the bit"),
    ];
    let mut vars: Vec<Variable> = kin
        .iter()
        .enumerate()
        .map(|(i, (n, s, u, desc))| {
            let display = match *u {
                "rad/s" => Some(RPM_UNIT),
                "m/s" if *n == "vz" => Some("m/h"),
                _ => None,
            };
            input(KIN + i, n, *s, u, display, desc)
        })
        .collect();
    vars.push(input(
        F_DRIVE,
        "F_drive",
        fz,
        "N",
        Some("kN"),
        "axial force the string applies to the bit (down)",
    ));
    vars.push(input(
        T_DRIVE,
        "T_drive",
        tb,
        "N.m",
        None,
        "torque the string applies to the bit",
    ));
    vars.extend(parameters(|n| !STRING_PARAMS.contains(&n)));
    let all: Vec<usize> = (0..=T_DRIVE).collect();
    let axial = [KIN + 2, KIN + 3];
    let lateral = [KIN, KIN + 1, KIN + 3];
    let mut o = Outputs(Vec::new());
    o.add(
        "Fx",
        Real,
        "N",
        "lateral force of the bit on the rock along x",
        &all,
    );
    o.add(
        "Fy",
        Real,
        "N",
        "lateral force of the bit on the rock along y",
        &all,
    );
    o.add(
        "Fz",
        Real,
        "N",
        "axial force of the bit on the rock (weight on bit)",
        &all,
    );
    o.add(
        "TOB",
        Real,
        "N.m",
        "torque of the rock on the bit, T_b",
        &all,
    );
    o.depths(&axial, &lateral);
    o.add(
        "held_rotation",
        Boolean,
        "1",
        "rotation held stuck: omega = 0 and T_drive within the static range",
        &all,
    );
    o.add(
        "held_axial",
        Boolean,
        "1",
        "axial motion held: vz = 0 and F_drive within the static range",
        &all,
    );
    o.add(
        "T_static_min",
        Real,
        "N.m",
        "lower end of the static torque range at zero speed",
        &all,
    );
    o.add(
        "T_static_max",
        Real,
        "N.m",
        "upper end of the static torque range at zero speed",
        &all,
    );
    o.add(
        "F_static_min",
        Real,
        "N",
        "lower end of the static axial force range at zero axial speed",
        &all,
    );
    o.add(
        "F_static_max",
        Real,
        "N",
        "upper end of the static axial force range at zero axial speed",
        &all,
    );
    o.add(
        "contact_events",
        Integer,
        "1",
        "lateral contact events committed so far",
        &[],
    );
    o.add(
        "blades_in_contact",
        Integer,
        "1",
        "blades in lateral contact at the current inputs",
        &lateral,
    );
    vars.extend(o.0);
    vars
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_sorted_and_unique() {
        for kind in FMU_KINDS {
            let v = kind.variables();
            assert!(
                v.windows(2).all(|w| w[0].vr < w[1].vr),
                "{kind:?} value references not sorted"
            );
            let mut names: Vec<_> = v.iter().map(|v| v.name.as_str()).collect();
            names.sort();
            names.dedup();
            assert_eq!(names.len(), v.len(), "{kind:?} names not unique");
            for var in v {
                assert_eq!(kind.variable(var.vr).map(|x| &x.name), Some(&var.name));
            }
        }
        assert_eq!(FmuKind::Dbtd.input_count(), 3);
        assert_eq!(FmuKind::BitRock.input_count(), 10);
    }
}
