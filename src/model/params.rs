//! Model parameters (Appendix B of the paper, in SI units) and their validation.
//!
//! Every parameter has a name, a unit and a description in [`PARAMETERS`], the one table
//! that the command-line tool, the FMU and the C API read, so that they cannot drift apart.

use super::num::{Num, short};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Which bit model runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// 4-DOF drill-bit time-delay model: axial profile U(Phi), lateral trajectory history.
    #[default]
    Dbtd,
    /// Axial-torsional RGD model: no lateral motion, single state-dependent delay.
    Rgd,
}

/// How the history (profile, trajectories, delay buffer) is initialised at t = 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum StartMode {
    /// As if the bit had been drilling steadily at the nominal inputs: the bottom is the
    /// helical surface of depth of cut 2 pi v0 / (N omega0) per blade, the springs are at
    /// their steady stretch and the bit moves at (omega0, v0).
    #[default]
    Steady,
    /// From rest on a flat bottom, springs relaxed, bit touching the rock.
    Rest,
}

/// What the hook imposes on the string's axial motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum AxialDrive {
    /// The paper's Eq. 1: the hook moves at the speed v0 and W0 is the static weight
    /// carried by the string's spring at t = 0; the weight on the bit follows from the
    /// rock.
    #[default]
    Rop,
    /// The hook load is regulated so that the string delivers the constant weight W0 to
    /// the bit (hook released at the bit's speed, spring and damper held at their static
    /// stretch); the rate of penetration follows from the rock. v0 is not used.
    Wob,
}

/// All parameters of one model instance, SI units throughout.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Equivalent mass of the string and bit, kg.
    pub m: f64,
    /// Equivalent moment of inertia, kg m^2 (Appendix B prints "kg").
    pub j: f64,
    /// Equivalent axial stiffness, N/m.
    pub k_a: f64,
    /// Equivalent lateral stiffness, N/m.
    pub k_b: f64,
    /// Equivalent torsional stiffness, N m/rad.
    pub k_t: f64,
    /// Equivalent axial damping, N s/m.
    pub c_a: f64,
    /// Equivalent lateral damping, N s/m.
    pub c_b: f64,
    /// Equivalent torsional damping, N m s/rad.
    pub c_t: f64,
    /// Bit radius, m.
    pub r: f64,
    /// Bit (gauge) height, m.
    pub b: f64,
    /// Intrinsic specific energy of the rock, Pa.
    pub eps: f64,
    /// Contact strength of the rock, Pa.
    pub sigma: f64,
    /// Cutter face inclination, -.
    pub zeta: f64,
    /// Bit-rock friction coefficient, -.
    pub mu: f64,
    /// Bit geometry parameter, -.
    pub gamma: f64,
    /// Wear-flat coefficient, -.
    pub kappa: f64,
    /// Maximum axial wear-flat length, m.
    pub l_am: f64,
    /// Maximum lateral wear-flat length, m.
    pub l_lm: f64,
    /// Maximum axial depth of cut (cutter exposure), m.
    pub d_ac: f64,
    /// Maximum lateral depth of cut (gauge exposure), m.
    pub d_lc: f64,
    /// Penalty stiffness of the rigid-body collision beyond the depth limits, N/m (not in
    /// the paper; see docs/model.md).
    pub k_p: f64,
    /// Extra viscous damping of a blade in lateral contact, N s/m, acting on the normal
    /// velocity while the lateral depth is positive. Not in the paper (an option); the
    /// default 0 keeps Eq. 4 as printed.
    pub c_contact: f64,
    /// Number of blades, 1..=16 (equally spaced unless `blade_angles_deg` places them).
    pub n_blades: u32,
    /// Regeneration order s: lateral passes kept in the trajectory history, >= 1.
    pub regen_order: u32,
    /// Angular nodes per revolution of the axial profile and of the trajectory and delay
    /// histories; a multiple of the blade count.
    pub angular_nodes: u32,
    /// Internal fixed time step, s.
    pub dt: f64,
    /// DBTD or RGD.
    pub model: ModelKind,
    /// Lateral cutting (Eqs. 12-16) on or off; off leaves only the axial-cutting lateral
    /// forces and the lateral spring and damper.
    pub lateral_cutting: bool,
    /// History initialisation.
    pub start: StartMode,
    /// Initial lateral offset of the bit centre along x, m (breaks the symmetry).
    pub x0: f64,
    /// Initial lateral offset of the bit centre along y, m.
    pub y0: f64,
    /// Nominal (initial) top-drive speed, rad/s.
    pub omega0: f64,
    /// Nominal (initial) hook speed, m/s.
    pub v0: f64,
    /// Nominal (initial) weight on bit W0, N.
    pub w0: f64,
    /// Damping ratio of the penalty collision (Eq. 9), -: the collision force gains
    /// `2 zeta_p sqrt(k_p m)` times the velocity into the rock, so that a collision is
    /// inelastic (the paper's rigid body) rather than a bounce on a spring. 0 = elastic.
    pub zeta_p: f64,
    /// Axial drive: imposed hook speed (Eq. 1, default) or imposed weight on bit.
    #[serde(deserialize_with = "axial_drive_since_v3")]
    pub axial_drive: AxialDrive,
    /// Start perturbation of the bit speed, rad/s, added to omega0 at a steady start so
    /// that the onset of stick-slip is set by the physics, not by round-off.
    #[serde(deserialize_with = "omega_kick_since_v3")]
    pub omega_kick: f64,
    /// Angle of each blade from the first, in the direction of rotation, degrees (Eq. 6's
    /// theta_i; entry i is blade i + 1). All zero (the default): equally spaced blades.
    /// Otherwise the first `n_blades` entries are the angles (the first 0, strictly
    /// increasing, below 360) and the rest are 0; each is taken at the nearest angular
    /// node ([`super::blades`]). Serialized as the list of the angles given (empty for
    /// equal spacing).
    #[serde(with = "blade_angles_serde")]
    pub blade_angles_deg: [f64; 16],
    /// The lateral sticking state (an option; see docs/model.md and
    /// [`crate::model::lateral_stick`]): a blade at its lateral cutting limit meets a rigid
    /// wall instead of the lateral penalty spring of Eq. 9; the bit centre stops at the
    /// collision and is held while the force on it lies within the wall's static range.
    #[serde(deserialize_with = "lateral_stick_since_v6")]
    pub lateral_stick: bool,
}

/// `blade_angles_deg` as the list of the angles given: came with snapshot format 5 (older
/// states had equally spaced blades); at most [`MAX_BLADES`] entries are read.
mod blade_angles_serde {
    use super::MAX_BLADES;
    use serde::de::{Deserializer, Error, SeqAccess, Visitor};
    use serde::ser::{SerializeSeq, Serializer};

    pub fn serialize<S: Serializer>(a: &[f64; MAX_BLADES], s: S) -> Result<S::Ok, S::Error> {
        let given = a.iter().rposition(|&x| x != 0.0).map_or(0, |i| i + 1);
        let mut seq = s.serialize_seq(Some(given))?;
        for x in &a[..given] {
            seq.serialize_element(x)?;
        }
        seq.end()
    }

    struct Angles;

    impl<'de> Visitor<'de> for Angles {
        type Value = [f64; MAX_BLADES];
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "a list of at most {MAX_BLADES} blade angles in degrees")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            let mut out = [0.0; MAX_BLADES];
            let mut i = 0;
            while let Some(x) = seq.next_element::<f64>()? {
                if i == MAX_BLADES {
                    return Err(A::Error::custom(format!(
                        "more than {MAX_BLADES} blade angles"
                    )));
                }
                out[i] = x;
                i += 1;
            }
            Ok(out)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; MAX_BLADES], D::Error> {
        if crate::model::persist::decoding_before(5) {
            return Ok([0.0; MAX_BLADES]);
        }
        d.deserialize_seq(Angles)
    }
}

/// `axial_drive` came with snapshot format 3: older states drove the hook speed.
fn axial_drive_since_v3<'de, D: serde::Deserializer<'de>>(d: D) -> Result<AxialDrive, D::Error> {
    super::persist::field_since(d, 3, AxialDrive::Rop)
}

/// `omega_kick` came with snapshot format 3: older states started without a kick.
fn omega_kick_since_v3<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    super::persist::field_since(d, 3, 0.0)
}

/// `lateral_stick` came with snapshot format 6: older states had only the penalty wall.
fn lateral_stick_since_v6<'de, D: serde::Deserializer<'de>>(d: D) -> Result<bool, D::Error> {
    super::persist::field_since(d, 6, false)
}

/// Revolutions per minute to rad/s.
pub const RPM: f64 = std::f64::consts::PI / 30.0;
/// Metres per hour to m/s.
pub const M_PER_H: f64 = 1.0 / 3600.0;

/// Names the tools (command line, parameter files, sweeps) take for a parameter in the
/// drilling engineer's units: (name, SI parameter, SI value per unit, unit).
pub const ALIASES: &[(&str, &str, f64, &str)] = &[
    ("rpm", "omega0", RPM, "r/min"),
    ("rop_m_per_h", "v0", M_PER_H, "m/h"),
    ("wob_kn", "w0", 1e3, "kN"),
    ("wob_n", "w0", 1.0, "N"),
];
/// Default start perturbation of the bit speed, rad/s (about 0.5 r/min).
pub const OMEGA_KICK: f64 = 0.05;
/// Largest start perturbation of the bit speed accepted, rad/s.
pub const MAX_OMEGA_KICK: f64 = 1.0;

impl Default for Params {
    fn default() -> Self {
        Params {
            m: 4.2e4,
            j: 184.0,
            k_a: 6.2e5,
            k_b: 2.6e5,
            k_t: 690.0,
            c_a: 4.9e3,
            c_b: 3.2e3,
            c_t: 8.74,
            r: 0.108,
            b: 0.100,
            eps: 30e6,
            sigma: 30e6,
            zeta: 0.6,
            mu: 0.6,
            gamma: 1.0,
            kappa: 14.0,
            l_am: 1.2e-3,
            l_lm: 2.0e-3,
            d_ac: 8.0e-3,
            d_lc: 2.0e-3,
            k_p: 1.0e9,
            c_contact: 0.0,
            n_blades: 4,
            regen_order: 12,
            angular_nodes: 7200,
            dt: 2.0e-4,
            model: ModelKind::Dbtd,
            lateral_cutting: true,
            start: StartMode::Steady,
            x0: 1.0e-4,
            y0: 0.0,
            omega0: 40.0 * RPM,
            v0: 18.0 * M_PER_H,
            w0: 50e3,
            zeta_p: 1.0,
            axial_drive: AxialDrive::Rop,
            omega_kick: OMEGA_KICK,
            blade_angles_deg: [0.0; MAX_BLADES],
            lateral_stick: false,
        }
    }
}

/// A parameter value that the model refuses, naming the parameter and the value.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamError {
    /// The value is NaN or infinite.
    NotFinite { name: &'static str, value: f64 },
    /// The value must be strictly positive.
    NotPositive { name: &'static str, value: f64 },
    /// The value must not be negative.
    Negative { name: &'static str, value: f64 },
    /// The value lies outside its allowed range.
    OutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    /// `angular_nodes` must be a multiple of the blade count.
    NotMultipleOfBlades {
        name: &'static str,
        value: f64,
        n_blades: u32,
    },
    /// The value must be a whole number (or 0/1 for a switch).
    NotInteger { name: &'static str, value: f64 },
    /// A whole number that the integer parameter cannot hold (negative, or beyond a
    /// `uint32_t`), outside the parameter's range `min..=max`. The C API reports it as
    /// `PARAM_NOT_INTEGER`, as it always has; the message gives the range.
    IntegerOutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    /// No parameter has this name.
    UnknownName(String),
    /// The histories these parameters imply need more memory than the budget
    /// ([`crate::model::budget`]).
    MemoryBudget {
        bytes: u64,
        limit: u64,
        n_blades: u32,
        regen_order: u32,
        angular_nodes: u32,
    },
    /// A blade angle breaks the layout rules (first 0, strictly increasing, below 360
    /// degrees, one angular node per blade): `rule` says which, in words.
    BladeAngle {
        name: &'static str,
        value: f64,
        rule: String,
    },
    /// `blade_angles_deg` gives another number of angles than `n_blades`.
    BladeAngleCount { given: usize, n_blades: u32 },
    /// `dt` is at or above the stability limit of the integration scheme for the mode
    /// named ([`crate::model::stability`]).
    UnstableStep {
        dt: f64,
        max_dt: f64,
        mode: &'static str,
        from: &'static str,
    },
    /// A term of the bit-rock law at the law's limits, `what` (a force in N or a torque
    /// in N m, the product of the parameters `from`), is too large to add up in doubles
    /// ([`crate::model::contact::check_law`]).
    LawOverflow {
        what: &'static str,
        from: &'static str,
        value: f64,
    },
    /// The steady start (`start = 0`) at the nominal top-drive speed `omega0` (rad/s) and
    /// hook speed `v0` (m/s) cuts `depth` (m) per blade against a rock force `fz` (N)
    /// that stretches the axial spring `stretch` (m), beyond the `limit` (m) at which a
    /// step stops the run as an axial runaway: the first step could only fail.
    SteadyStartOutOfReach {
        omega0: f64,
        v0: f64,
        depth: f64,
        fz: f64,
        stretch: f64,
        limit: f64,
    },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::NotFinite { name, value } => {
                write!(
                    f,
                    "parameter {name} = {} is not a finite number",
                    Num(*value)
                )
            }
            ParamError::NotPositive { name, value } => {
                write!(
                    f,
                    "parameter {name} = {} must be greater than zero",
                    Num(*value)
                )
            }
            ParamError::Negative { name, value } => {
                write!(f, "parameter {name} = {} must not be negative", Num(*value))
            }
            ParamError::OutOfRange {
                name,
                value,
                min,
                max,
            }
            | ParamError::IntegerOutOfRange {
                name,
                value,
                min,
                max,
            } => {
                write!(
                    f,
                    "parameter {name} = {} is outside {}..={}",
                    Num(*value),
                    Num(*min),
                    Num(*max)
                )
            }
            ParamError::NotMultipleOfBlades {
                name,
                value,
                n_blades,
            } => write!(
                f,
                "parameter {name} = {} must be a multiple of the blade count {n_blades}",
                Num(*value)
            ),
            ParamError::NotInteger { name, value } => {
                write!(
                    f,
                    "parameter {name} = {} must be a whole number",
                    Num(*value)
                )
            }
            ParamError::UnknownName(name) => write!(f, "no parameter is named {name:?}"),
            ParamError::MemoryBudget {
                bytes,
                limit,
                n_blades,
                regen_order,
                angular_nodes,
            } => {
                let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
                write!(
                    f,
                    "parameters n_blades = {n_blades}, regen_order = {regen_order}, angular_nodes = {angular_nodes} \
                     need about {:.2} GiB of history, more than the {:.2} GiB a model may hold",
                    gib(*bytes),
                    gib(*limit)
                )
            }
            ParamError::BladeAngle { name, value, rule } => {
                write!(f, "parameter {name} = {} deg {rule}", Num(*value))
            }
            ParamError::BladeAngleCount { given, n_blades } => write!(
                f,
                "parameter blade_angles_deg gives {given} blade angles (blade_angle_deg[1..={given}]) \
                 for n_blades = {n_blades}: give one angle per blade, or none (all 0) for equal spacing"
            ),
            ParamError::UnstableStep {
                dt,
                max_dt,
                mode,
                from,
            } if *max_dt < MIN_DT => write!(
                f,
                "parameter dt = {} s is too large for the {mode} mode (set by {from}): the \
                 integration would be unstable; the largest stable dt, {}, is below \
                 the smallest dt allowed ({MIN_DT:e} s): make {from} less extreme",
                Num(*dt),
                if *max_dt > 0.0 {
                    format!("{max_dt:.3e} s")
                } else {
                    "0 s to double precision".to_string()
                }
            ),
            ParamError::UnstableStep {
                dt,
                max_dt,
                mode,
                from,
            } => write!(
                f,
                "parameter dt = {} s is too large for the {mode} mode (set by {from}): the \
                 integration would be unstable; the largest stable dt is {max_dt:.3e} s",
                Num(*dt)
            ),
            ParamError::LawOverflow { what, from, value } => write!(
                f,
                "parameters {from} make {what} of one blade at the law's limits {value:e}, \
                 too large for the law's sums over the blades to stay finite numbers: make \
                 them less extreme"
            ),
            ParamError::SteadyStartOutOfReach {
                omega0,
                v0,
                depth,
                fz,
                stretch,
                limit,
            } => write!(
                f,
                "parameters omega0 = {} rad/s ({} r/min) and v0 = {} m/s ({} m/h) give a steady \
                 start (start = 0) that cuts {} mm per blade against a rock force of {} N: the \
                 axial spring would be stretched {} m, beyond the {} m at which a step stops the \
                 run as an axial runaway, so no run could start; start from rest (start = 1), \
                 impose the weight on bit (axial_drive = 1), or turn faster or lower the hook speed",
                Num(*omega0),
                short(omega0 / RPM),
                Num(*v0),
                short(v0 / M_PER_H),
                short(depth * 1e3),
                short(*fz),
                short(*stretch),
                short(*limit)
            ),
        }
    }
}

impl std::error::Error for ParamError {}

/// The kind of value a parameter holds, for tools that present it (FMI types, C API).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKind {
    /// A real number in SI units.
    Real,
    /// A whole number.
    Integer,
    /// A switch, 0 or 1.
    Boolean,
}

/// The physical range of a parameter: checked by [`Params::validate`] and written as
/// `min`/`max` into the FMUs' descriptions, so that both read the same bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// Any finite value (a switch, or a range that depends on other parameters and is
    /// checked by [`Params::validate`] itself).
    Finite,
    /// Greater than zero.
    Positive,
    /// Zero or more.
    NonNegative,
    /// Within `min..=max` with `min > 0`: zero or less is refused as not positive (the
    /// status a C caller sees for `dt = 0`), anything else outside as out of range.
    PositiveWithin(f64, f64),
    /// Within `min..=max`.
    Range(f64, f64),
}

impl Bound {
    /// Lower and upper limits as a description writes them; both inclusive, so a
    /// parameter that must be greater than zero shows `min = 0`.
    pub fn limits(self) -> (Option<f64>, Option<f64>) {
        match self {
            Bound::Finite => (None, None),
            Bound::Positive | Bound::NonNegative => (Some(0.0), None),
            Bound::PositiveWithin(min, max) | Bound::Range(min, max) => (Some(min), Some(max)),
        }
    }

    /// Checks a finite value of the parameter `name`.
    pub fn check(self, name: &'static str, value: f64) -> Result<(), ParamError> {
        match self {
            Bound::Finite => Ok(()),
            Bound::Positive | Bound::PositiveWithin(..) if value <= 0.0 => {
                Err(ParamError::NotPositive { name, value })
            }
            Bound::NonNegative if value < 0.0 => Err(ParamError::Negative { name, value }),
            Bound::PositiveWithin(min, max) | Bound::Range(min, max)
                if !(min..=max).contains(&value) =>
            {
                Err(ParamError::OutOfRange {
                    name,
                    value,
                    min,
                    max,
                })
            }
            _ => Ok(()),
        }
    }
}

/// What the table knows of one parameter.
pub struct ParamInfo {
    /// Name used by `--set`, parameter files, the FMU and the C API.
    pub name: &'static str,
    /// SI unit ("1" for dimensionless).
    pub unit: &'static str,
    /// One line for people.
    pub description: &'static str,
    /// Value kind.
    pub kind: ParamKind,
    /// Physical range, checked by [`Params::validate`].
    pub bound: Bound,
    /// Reads the value as f64.
    pub get: fn(&Params) -> f64,
    /// Writes the value; integer and switch values must be whole.
    pub set: fn(&mut Params, f64),
}

macro_rules! real {
    ($field:ident, $unit:expr, $bound:expr, $desc:expr) => {
        ParamInfo {
            name: stringify!($field),
            unit: $unit,
            description: $desc,
            kind: ParamKind::Real,
            bound: $bound,
            get: |p| p.$field,
            set: |p, v| p.$field = v,
        }
    };
}

macro_rules! integer {
    ($field:ident, $bound:expr, $desc:expr) => {
        ParamInfo {
            name: stringify!($field),
            unit: "1",
            description: $desc,
            kind: ParamKind::Integer,
            bound: $bound,
            get: |p| p.$field as f64,
            set: |p, v| p.$field = v as u32,
        }
    };
}

/// The entry of blade `$n`'s angle (1-based), `blade_angles_deg[$i]` with `$i = $n - 1`.
macro_rules! blade_angle {
    ($i:literal, $n:literal) => {
        ParamInfo {
            name: concat!("blade_angle_deg[", stringify!($n), "]"),
            unit: "deg",
            description: concat!(
                "angle of blade ",
                stringify!($n),
                " from blade 1 in the direction of rotation, below 360 (all 0: equally spaced blades)"
            ),
            kind: ParamKind::Real,
            bound: Range(0.0, 360.0),
            get: |p| p.blade_angles_deg[$i],
            set: |p, v| p.blade_angles_deg[$i] = v,
        }
    };
}

use Bound::{Finite, NonNegative, Positive, PositiveWithin, Range};

/// Largest regeneration order s.
pub const MAX_REGEN_ORDER: u32 = 1000;
/// Fewest and most angular nodes per revolution.
pub const ANGULAR_NODES_RANGE: (u32, u32) = (64, 1_000_000);
/// Largest internal time step, s.
pub const MAX_DT: f64 = 0.01;
/// Smallest internal time step, s (0.01 us, 20,000 times finer than the default): below it
/// a short communication step alone would need millions of internal steps (dt = 1e-12 s made
/// a 2 ms advance run for over an hour), and no stiffness of this model needs it.
pub const MIN_DT: f64 = 1e-8;
/// Largest nominal top-drive speed magnitude, rad/s.
pub const MAX_OMEGA0: f64 = 100.0;

/// Every parameter, in a fixed order (the FMU's value references follow it).
pub static PARAMETERS: &[ParamInfo] = &[
    real!(m, "kg", Positive, "equivalent mass of string and bit"),
    real!(j, "kg.m2", Positive, "equivalent moment of inertia"),
    real!(k_a, "N/m", Positive, "equivalent axial stiffness"),
    real!(k_b, "N/m", Positive, "equivalent lateral stiffness"),
    real!(k_t, "N.m/rad", Positive, "equivalent torsional stiffness"),
    real!(c_a, "N.s/m", NonNegative, "equivalent axial damping"),
    real!(c_b, "N.s/m", NonNegative, "equivalent lateral damping"),
    real!(
        c_t,
        "N.m.s/rad",
        NonNegative,
        "equivalent torsional damping"
    ),
    real!(r, "m", Positive, "bit radius"),
    real!(b, "m", Positive, "bit gauge height"),
    real!(eps, "Pa", Positive, "intrinsic specific energy of the rock"),
    real!(sigma, "Pa", Positive, "contact strength of the rock"),
    real!(zeta, "1", NonNegative, "cutter face inclination"),
    real!(mu, "1", NonNegative, "bit-rock friction coefficient"),
    real!(gamma, "1", NonNegative, "bit geometry parameter"),
    real!(kappa, "1", Positive, "wear-flat coefficient"),
    real!(l_am, "m", Positive, "maximum axial wear-flat length"),
    real!(l_lm, "m", Positive, "maximum lateral wear-flat length"),
    real!(d_ac, "m", Positive, "maximum axial depth of cut"),
    real!(d_lc, "m", Positive, "maximum lateral depth of cut"),
    real!(
        k_p,
        "N/m",
        Positive,
        "penalty stiffness beyond the depth-of-cut limits"
    ),
    real!(
        c_contact,
        "N.s/m",
        NonNegative,
        "lateral contact damping, an optional added assumption (default 0)"
    ),
    integer!(
        n_blades,
        Range(1.0, MAX_BLADES as f64),
        "number of blades, 1..16 (equally spaced unless blade_angle_deg[i] places them)"
    ),
    integer!(
        regen_order,
        Range(1.0, MAX_REGEN_ORDER as f64),
        "regeneration order s of the lateral history"
    ),
    integer!(
        angular_nodes,
        Range(ANGULAR_NODES_RANGE.0 as f64, ANGULAR_NODES_RANGE.1 as f64),
        "angular nodes per revolution of the histories (a multiple of n_blades)"
    ),
    real!(
        dt,
        "s",
        PositiveWithin(MIN_DT, MAX_DT),
        "internal fixed time step"
    ),
    ParamInfo {
        name: "model",
        unit: "1",
        description: "0 = DBTD, 1 = RGD",
        kind: ParamKind::Integer,
        bound: Range(0.0, 1.0),
        get: |p| match p.model {
            ModelKind::Dbtd => 0.0,
            ModelKind::Rgd => 1.0,
        },
        set: |p, v| {
            p.model = if v == 1.0 {
                ModelKind::Rgd
            } else {
                ModelKind::Dbtd
            }
        },
    },
    ParamInfo {
        name: "lateral_cutting",
        unit: "1",
        description: "lateral cutting on (1) or off (0)",
        kind: ParamKind::Boolean,
        bound: Finite,
        get: |p| p.lateral_cutting as u8 as f64,
        set: |p, v| p.lateral_cutting = v != 0.0,
    },
    ParamInfo {
        name: "start",
        unit: "1",
        description: "history at t = 0: 0 = steady drilling, 1 = rest on a flat bottom",
        kind: ParamKind::Integer,
        bound: Range(0.0, 1.0),
        get: |p| match p.start {
            StartMode::Steady => 0.0,
            StartMode::Rest => 1.0,
        },
        set: |p, v| {
            p.start = if v == 1.0 {
                StartMode::Rest
            } else {
                StartMode::Steady
            }
        },
    },
    real!(
        x0,
        "m",
        Finite,
        "initial lateral offset of the bit centre along x (|x0| < d_lc)"
    ),
    real!(
        y0,
        "m",
        Finite,
        "initial lateral offset of the bit centre along y (|y0| < d_lc)"
    ),
    real!(
        omega0,
        "rad/s",
        Range(-MAX_OMEGA0, MAX_OMEGA0),
        "nominal top-drive speed (initial input)"
    ),
    real!(v0, "m/s", NonNegative, "nominal hook speed (initial input)"),
    real!(
        w0,
        "N",
        NonNegative,
        "weight on bit W0 (initial input): the static weight of the string at t = 0 with axial_drive = 0 (imposed ROP), the weight held on the bit with axial_drive = 1 (imposed WOB)"
    ),
    real!(
        zeta_p,
        "1",
        NonNegative,
        "damping ratio of the penalty collision, an added assumption (0 = elastic, literal)"
    ),
    ParamInfo {
        name: "axial_drive",
        unit: "1",
        description: "0 = imposed ROP (hook speed v0, Eq. 1), 1 = imposed WOB (weight W0 held on the bit, v0 unused)",
        kind: ParamKind::Integer,
        bound: Range(0.0, 1.0),
        get: |p| match p.axial_drive {
            AxialDrive::Rop => 0.0,
            AxialDrive::Wob => 1.0,
        },
        set: |p, v| {
            p.axial_drive = if v == 1.0 {
                AxialDrive::Wob
            } else {
                AxialDrive::Rop
            }
        },
    },
    real!(
        omega_kick,
        "rad/s",
        Range(-MAX_OMEGA_KICK, MAX_OMEGA_KICK),
        "start perturbation of the bit speed, added to omega0 at a steady start"
    ),
    blade_angle!(0, 1),
    blade_angle!(1, 2),
    blade_angle!(2, 3),
    blade_angle!(3, 4),
    blade_angle!(4, 5),
    blade_angle!(5, 6),
    blade_angle!(6, 7),
    blade_angle!(7, 8),
    blade_angle!(8, 9),
    blade_angle!(9, 10),
    blade_angle!(10, 11),
    blade_angle!(11, 12),
    blade_angle!(12, 13),
    blade_angle!(13, 14),
    blade_angle!(14, 15),
    blade_angle!(15, 16),
    ParamInfo {
        name: "lateral_stick",
        unit: "1",
        description: "lateral sticking state, an added option: 1 = a blade at its lateral cutting limit meets a rigid wall (the centre stops at the collision and is held within the wall's static friction range), 0 = the penalty collision of Eq. 9",
        kind: ParamKind::Boolean,
        bound: Finite,
        get: |p| p.lateral_stick as u8 as f64,
        set: |p, v| p.lateral_stick = v != 0.0,
    },
];

/// Largest blade count supported (per-blade outputs are sized for it).
pub const MAX_BLADES: usize = 16;

// `Params::blade_angles_deg` holds one angle per blade slot (its length is written out:
// a named constant there trips a compiler bug in clippy's MIR check of its users).
const _: () = assert!(MAX_BLADES == 16);

/// Names of the blade angles, blade 1 first (the FMUs' and the C API's per-blade names).
pub const BLADE_ANGLE_NAMES: [&str; MAX_BLADES] = [
    "blade_angle_deg[1]",
    "blade_angle_deg[2]",
    "blade_angle_deg[3]",
    "blade_angle_deg[4]",
    "blade_angle_deg[5]",
    "blade_angle_deg[6]",
    "blade_angle_deg[7]",
    "blade_angle_deg[8]",
    "blade_angle_deg[9]",
    "blade_angle_deg[10]",
    "blade_angle_deg[11]",
    "blade_angle_deg[12]",
    "blade_angle_deg[13]",
    "blade_angle_deg[14]",
    "blade_angle_deg[15]",
    "blade_angle_deg[16]",
];

impl ParamInfo {
    /// Checks a raw value against this parameter's kind before it is stored.
    fn check_kind(&self, value: f64) -> Result<(), ParamError> {
        if !value.is_finite() {
            return Err(ParamError::NotFinite {
                name: self.name,
                value,
            });
        }
        match self.kind {
            ParamKind::Real => Ok(()),
            // A whole number beyond what the parameter holds (negative, or 1e10 for
            // regen_order) is out of its range, not "not whole".
            ParamKind::Integer
                if value.fract() == 0.0 && !(0.0..=u32::MAX as f64).contains(&value) =>
            {
                let (min, max) = match self.bound {
                    Bound::Range(min, max) => (min, max),
                    _ => (0.0, u32::MAX as f64),
                };
                Err(ParamError::IntegerOutOfRange {
                    name: self.name,
                    value,
                    min,
                    max,
                })
            }
            ParamKind::Integer if value.fract() == 0.0 => {
                // The modes are enumerations: a value outside them has no meaning to store.
                if matches!(self.name, "model" | "start" | "axial_drive") {
                    return self.bound.check(self.name, value);
                }
                Ok(())
            }
            ParamKind::Boolean if value == 0.0 || value == 1.0 => Ok(()),
            _ => Err(ParamError::NotInteger {
                name: self.name,
                value,
            }),
        }
    }
}

impl Params {
    /// Looks a parameter up by name.
    pub fn info(name: &str) -> Result<&'static ParamInfo, ParamError> {
        PARAMETERS
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| ParamError::UnknownName(name.to_string()))
    }

    /// Reads a parameter by name.
    pub fn get(&self, name: &str) -> Result<f64, ParamError> {
        Ok((Self::info(name)?.get)(self))
    }

    /// Writes a parameter by name. The value is checked for its kind (finite, whole for
    /// integers, 0/1 for switches); call [`Params::validate`] for the physical checks.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let info = Self::info(name)?;
        info.check_kind(value)?;
        (info.set)(self, value);
        Ok(())
    }

    /// Refuses non-physical values with an error naming the parameter and the value:
    /// every entry's [`Bound`] from [`PARAMETERS`], then the checks that relate parameters.
    pub fn validate(&self) -> Result<(), ParamError> {
        for info in PARAMETERS {
            let value = (info.get)(self);
            if !value.is_finite() {
                return Err(ParamError::NotFinite {
                    name: info.name,
                    value,
                });
            }
        }
        for info in PARAMETERS {
            info.bound.check(info.name, (info.get)(self))?;
        }
        self.validate_relations()?;
        super::contact::check_law(self)?;
        super::budget::check(self)?;
        super::stability::check(self)
    }

    /// The bounds that depend on other parameters (not expressible as a fixed min/max).
    fn validate_relations(&self) -> Result<(), ParamError> {
        if self.angular_nodes % self.n_blades != 0 {
            return Err(ParamError::NotMultipleOfBlades {
                name: "angular_nodes",
                value: self.angular_nodes as f64,
                n_blades: self.n_blades,
            });
        }
        self.validate_blade_angles()?;
        for (name, value) in [("x0", self.x0), ("y0", self.y0)] {
            if value.abs() >= self.d_lc {
                let max = self.d_lc;
                return Err(ParamError::OutOfRange {
                    name,
                    value,
                    min: -max,
                    max,
                });
            }
        }
        Ok(())
    }

    /// The blade-angle rules: none given (equal spacing) or one per blade, the first 0,
    /// strictly increasing, below 360 degrees, and no two on the same angular node.
    fn validate_blade_angles(&self) -> Result<(), ParamError> {
        let a = &self.blade_angles_deg;
        if let Some(i) = a.iter().position(|x| !x.is_finite()) {
            return Err(ParamError::NotFinite {
                name: BLADE_ANGLE_NAMES[i],
                value: a[i],
            });
        }
        let given = super::blades::angles_given(self);
        if given == 0 {
            return Ok(());
        }
        if given != self.n_blades as usize {
            return Err(ParamError::BladeAngleCount {
                given,
                n_blades: self.n_blades,
            });
        }
        let rule = |i: usize, rule: String| ParamError::BladeAngle {
            name: BLADE_ANGLE_NAMES[i],
            value: a[i],
            rule,
        };
        if a[0] != 0.0 {
            return Err(rule(
                0,
                "must be 0: the blade angles are measured from the first blade".into(),
            ));
        }
        for i in 1..given {
            if a[i] <= a[i - 1] {
                return Err(rule(
                    i,
                    format!(
                        "must be greater than {} = {} deg: the blade angles increase strictly",
                        BLADE_ANGLE_NAMES[i - 1],
                        a[i - 1]
                    ),
                ));
            }
            if a[i] >= 360.0 {
                return Err(rule(
                    i,
                    "must be below 360 deg (an angle from the first blade)".into(),
                ));
            }
            let node = |x: f64| super::blades::node_of_angle(x, self.angular_nodes);
            if node(a[i]) == node(a[i - 1]) || node(a[i]) == self.angular_nodes as i64 {
                return Err(rule(
                    i,
                    format!(
                        "lies on the same angular node as {}: with angular_nodes = {} the \
                         blades must be at least {} deg apart",
                        if node(a[i]) == self.angular_nodes as i64 {
                            BLADE_ANGLE_NAMES[0]
                        } else {
                            BLADE_ANGLE_NAMES[i - 1]
                        },
                        self.angular_nodes,
                        360.0 / self.angular_nodes as f64
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blade_angle_entries_are_the_named_slots_in_order() {
        let first = PARAMETERS
            .iter()
            .position(|i| i.name == BLADE_ANGLE_NAMES[0])
            .unwrap();
        let mut p = Params::default();
        for (k, name) in BLADE_ANGLE_NAMES.iter().enumerate() {
            let info = &PARAMETERS[first + k];
            assert_eq!(info.name, *name);
            (info.set)(&mut p, 10.0 + k as f64);
            assert_eq!(p.blade_angles_deg[k], 10.0 + k as f64);
            assert_eq!((info.get)(&p), 10.0 + k as f64);
        }
        // Then lateral_stick (C API 1.5), the last entry.
        assert_eq!(PARAMETERS[first + MAX_BLADES].name, "lateral_stick");
        assert_eq!(first + MAX_BLADES + 1, PARAMETERS.len());
    }
}
