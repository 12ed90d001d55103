//! What a variable table is made of, and the helpers every FMU's table is built with:
//! [`input`], [`parameter`] (and [`core_parameters`] for the core's parameter table) and
//! [`OutputTable`], where each output is declared with the getter that reads it. Each
//! FMU's own table is in its file ([`super::dbtd`], [`super::bitrock`],
//! [`super::drill_string`]); it is the one source of truth for value references, names,
//! causality, variability, initial, start values, units, bounds and feedthrough. The
//! instances dispatch on these tables and the packager writes modelDescription.xml from
//! them ([`super::description`]).
//!
//! Value references: inputs from 0, parameters at 100 + their index in the parameter
//! table ([`PARAMETERS`] for DBTD and BitRock), outputs at 1000 + their output index.

use super::instance::{Outcome, Refusal};
use crate::model::{MAX_BLADES, PARAMETERS, ParamKind, Params};

pub use super::seam::{FMU_KINDS, FmuKind};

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

/// Real signals are continuous, Integer and Boolean ones change only at communication
/// points.
fn signal_variability(ty: ScalarType) -> Variability {
    if ty == ScalarType::Real {
        Variability::Continuous
    } else {
        Variability::Discrete
    }
}

/// The top-drive inputs omega0, v0 and w0 (value references 0, 1, 2) with the core's
/// defaults as start values; `v0` and `w0` describe what the two mean in this FMU.
pub fn top_drive_inputs(v0: &str, w0: &str) -> [Variable; 3] {
    let d = crate::model::Params::default();
    let real = ScalarType::Real;
    [
        input(
            0,
            "omega0",
            real,
            d.omega0,
            "rad/s",
            Some(RPM_UNIT),
            "top-drive speed",
        ),
        input(1, "v0", real, d.v0, "m/s", Some("m/h"), v0),
        input(2, "w0", real, d.w0, "N", Some("kN"), w0),
    ]
}

/// Input number `i` (value reference `i`).
pub fn input(
    i: usize,
    name: &str,
    ty: ScalarType,
    start: f64,
    unit: &'static str,
    display: Option<&'static str>,
    desc: &str,
) -> Variable {
    Variable {
        vr: i as u32,
        name: name.to_string(),
        ty,
        causality: Causality::Input,
        variability: signal_variability(ty),
        initial: None,
        start: Some(start),
        unit: unit_for(ty, unit),
        display_unit: display,
        min: None,
        max: None,
        description: desc.to_string(),
        binding: Binding::Input(i),
        feedthrough: Vec::new(),
    }
}

/// Parameter `i` of an FMU's parameter table (value reference 100 + `i`), with the bounds
/// its model checks.
#[allow(clippy::too_many_arguments)]
pub fn parameter(
    i: usize,
    name: &str,
    ty: ScalarType,
    start: f64,
    unit: &'static str,
    (min, max): (Option<f64>, Option<f64>),
    desc: &str,
) -> Variable {
    Variable {
        vr: PARAM_VR_BASE + i as u32,
        name: name.to_string(),
        ty,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        start: Some(start),
        unit: unit_for(ty, unit),
        display_unit: None,
        min,
        max,
        description: desc.to_string(),
        binding: Binding::Param(i),
        feedthrough: Vec::new(),
    }
}

/// The core's parameters that `keep` accepts, at value reference 100 + their index in
/// [`PARAMETERS`], with the bounds `Params::validate` checks (from the same table entry).
pub fn core_parameters(keep: impl Fn(&str) -> bool) -> Vec<Variable> {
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
            let bounds = match ty {
                ScalarType::Boolean => (None, None),
                _ => p.bound.limits(),
            };
            parameter(
                i,
                p.name,
                ty,
                (p.get)(&defaults),
                p.unit,
                bounds,
                p.description,
            )
        })
        .collect()
}

/// Value of core parameter `i` (an index in [`PARAMETERS`]).
pub fn core_parameter(p: &Params, i: usize) -> f64 {
    (PARAMETERS[i].get)(p)
}

/// Sets core parameters (pairs of index in [`PARAMETERS`] and value), each checked by its
/// table entry; none is stored if one is refused.
pub fn set_core_parameters(p: &mut Params, values: &[(usize, f64)]) -> Outcome<()> {
    let mut q = *p;
    for &(i, v) in values {
        q.set(PARAMETERS[i].name, v)
            .map_err(|e| Refusal::error(e.to_string()))?;
    }
    *p = q;
    Ok(())
}

/// Reads one output from a model's view `V` of its current state.
pub type Getter<V> = Box<dyn Fn(&V) -> f64 + Send + Sync>;

/// One output: its declaration and its getter.
pub struct Output<V> {
    /// The declaration.
    pub variable: Variable,
    /// How to read it (Booleans and Integers as whole numbers).
    pub get: Getter<V>,
}

/// The outputs of one FMU in output-number order, each declared beside the getter that
/// reads it from the model's view `V`: the one list of outputs.
pub struct OutputTable<V>(Vec<Output<V>>);

/// The per-blade depths of a view: blade count, axial and lateral depths (m; lateral
/// minus infinity where no wall is met).
pub type BladeDepths<V> = fn(&V) -> (usize, &[f64; MAX_BLADES], &[f64; MAX_BLADES]);

impl<V: 'static> OutputTable<V> {
    /// An empty table.
    pub fn new() -> Self {
        OutputTable(Vec::new())
    }

    /// Appends an output with the next output number; returns its declaration for
    /// further attributes.
    pub fn add(
        &mut self,
        name: impl Into<String>,
        ty: ScalarType,
        unit: &'static str,
        desc: impl Into<String>,
        ft: &[usize],
        get: impl Fn(&V) -> f64 + Send + Sync + 'static,
    ) -> &mut Variable {
        let i = self.0.len();
        self.0.push(Output {
            variable: Variable {
                vr: OUTPUT_VR_BASE + i as u32,
                name: name.into(),
                ty,
                causality: Causality::Output,
                variability: signal_variability(ty),
                initial: Some(Initial::Calculated),
                start: None,
                unit: unit_for(ty, unit),
                display_unit: None,
                min: None,
                max: None,
                description: desc.into(),
                binding: Binding::Output(i),
                feedthrough: ft.to_vec(),
            },
            get: Box::new(get),
        });
        &mut self.0[i].variable
    }

    /// The per-blade depths `d_a[i]`, `d_l[i]`, i = 1..=16: the blade count is a parameter
    /// that may be set until initialization, while an FMI 2.0 description is fixed, so every
    /// slot the core supports is declared; blades beyond `n_blades` read 0 and
    /// [`NO_WALL_DEPTH`], as does a lateral depth where no wall is met.
    pub fn depths(&mut self, ft_axial: &[usize], ft_lateral: &[usize], blades: BladeDepths<V>) {
        for i in 0..MAX_BLADES {
            self.add(
                format!("d_a[{}]", i + 1),
                ScalarType::Real,
                "m",
                format!(
                    "axial depth of cut of blade {} (0 for blades beyond n_blades)",
                    i + 1
                ),
                ft_axial,
                move |v| {
                    let (n, d_a, _) = blades(v);
                    if i < n { d_a[i] } else { 0.0 }
                },
            );
        }
        for i in 0..MAX_BLADES {
            self.add(
                format!("d_l[{}]", i + 1),
                ScalarType::Real,
                "m",
                format!(
                    "lateral depth of cut of blade {}; {NO_WALL_DEPTH} m where no wall is met",
                    i + 1
                ),
                ft_lateral,
                move |v| {
                    let (n, _, d_l) = blades(v);
                    if i < n && d_l[i].is_finite() {
                        d_l[i]
                    } else {
                        NO_WALL_DEPTH
                    }
                },
            );
        }
    }

    /// The declarations.
    pub fn variables(&self) -> impl Iterator<Item = Variable> + '_ {
        self.0.iter().map(|o| o.variable.clone())
    }

    /// Every output's value at the view `v`, by output number.
    pub fn values(&self, v: &V) -> Vec<f64> {
        self.0.iter().map(|o| (o.get)(v)).collect()
    }
}

impl<V: 'static> Default for OutputTable<V> {
    fn default() -> Self {
        Self::new()
    }
}

/// The input start values of a variable table, by input number.
pub fn input_starts<const N: usize>(vars: &[Variable]) -> [f64; N] {
    let mut out = [0.0; N];
    for v in vars {
        if let Binding::Input(i) = v.binding {
            out[i] = v.start.unwrap_or(0.0);
        }
    }
    out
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
