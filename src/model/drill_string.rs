//! A drill string of `n` lumped axial-torsional elements between the top drive and the bit,
//! for coupling to a separate bit-rock interaction (BitRock.fmu, [`super::BitRock`]).
//!
//! Layout. Node 0 is the top drive (its angle and the hook position are imposed); nodes
//! 1..=n carry a mass and a moment of inertia, node n is the bit. Spring i joins node i-1 to
//! node i, with a viscous damper in parallel (material damping, on the relative speed); each
//! node may also have a viscous damper against the borehole (mud, on its absolute speed).
//! The bottom node also moves laterally (x, y) on a lateral spring and damper, to carry the
//! bit's lateral motion. The weight on bit W0 is a constant downward force on the bit node,
//! as in the lumped model of Eq. 1; the hook moves at the hook speed v0 (imposed ROP).
//!
//! Elements come either from equivalent lumped values (the paper's Appendix B: the single
//! element of [`super::Model`], split into n equal masses and n stiffer springs in series)
//! or from sections users know (length, outer and inner diameter, Young's and shear moduli,
//! density, damping), cut into n elements of equal length.
//!
//! Time stepping is the core's scheme ([`super::stepper`]): semi-implicit (symplectic)
//! Euler, the bit's loads held over the step, a bit speed that would change sign stopped at
//! zero, the top-drive angle and hook position integrated by the trapezoidal rule. With one
//! element it is the string of [`super::Model`] operation for operation. A chain of many
//! short elements is stiffer than one element, so each internal step `dt` is split into the
//! fewest equal sub-steps that keep the explicit scheme stable for the stiffest mode (see
//! [`stable_step`]); the bit's loads stay those of the communication point. The scheme is
//! explicit rather than implicit so that one element reproduces the core bitwise.
//!
//! Stick. A bit whose rotation (or axial motion) the interaction holds stays at zero speed
//! for the whole call to [`DrillString::advance_to`], while the rest of the string moves; a
//! bit speed that reaches zero within a call is held for the rest of it. The interaction
//! decides at the next call, from the drive then, whether it stays held.

use super::bit_node::{self, BitNode, LateralSupport, NodeLoads};
use super::contact::{Kinematics, Loads};
use super::num::{Num, short};
use super::params::{M_PER_H, MIN_DT, Params, RPM, StartMode};
use super::persist::{self, SnapshotError, SnapshotKind};
use super::stepper::{
    Clock, Inputs, MAX_STEPS_PER_CALL, START_TIME_RESOLUTION, resolves_step, runaway_stretch,
    time_spacing,
};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::fmt;

/// Most elements a string may have (bounds the memory an untrusted parameter can ask for).
pub const MAX_ELEMENTS: u32 = 10_000;
/// Most sections a string may have.
pub const MAX_SECTIONS: usize = 64;
/// Most sub-steps per internal step before the string is refused as too stiff for `dt`.
pub const MAX_SUBSTEPS: u32 = 1000;
/// Fraction of the stability limit used as the sub-step.
pub const STABILITY_MARGIN: f64 = 0.8;

/// One section of the string (drill pipe, heavy-weight pipe, collars), SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Section {
    /// Length, m.
    pub length: f64,
    /// Outer diameter, m.
    pub od: f64,
    /// Inner diameter, m (0 for a solid bar).
    pub id: f64,
    /// Young's modulus, Pa.
    pub young: f64,
    /// Shear modulus, Pa.
    pub shear: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Axial material damping: the retardation time of a Kelvin-Voigt solid, s (a spring
    /// of stiffness k gets a damper tau k in parallel).
    pub tau_axial: f64,
    /// Torsional material damping: Kelvin-Voigt retardation time, s.
    pub tau_torsional: f64,
    /// Axial viscous damping against the borehole per metre of string, N s/m per m.
    pub mud_axial: f64,
    /// Torsional viscous damping against the borehole per metre, N m s/rad per m.
    pub mud_torsional: f64,
}

impl Section {
    /// Cross-section area, m^2.
    pub fn area(&self) -> f64 {
        0.25 * PI * (self.od * self.od - self.id * self.id)
    }

    /// Polar second moment of area, m^4.
    pub fn polar_moment(&self) -> f64 {
        PI / 32.0 * (self.od.powi(4) - self.id.powi(4))
    }

    /// Torsional wave speed sqrt(G / rho), m/s.
    pub fn torsional_wave_speed(&self) -> f64 {
        (self.shear / self.density).sqrt()
    }

    /// Axial wave speed sqrt(E / rho), m/s.
    pub fn axial_wave_speed(&self) -> f64 {
        (self.young / self.density).sqrt()
    }

    /// 5 in drill pipe (19.5 lb/ft, 4.276 in bore), steel, `length` m, with the material
    /// damping of the paper's lumped values (c / k of Appendix B).
    pub fn drill_pipe(length: f64) -> Section {
        Section {
            length,
            od: 5.0 * INCH,
            id: 4.276 * INCH,
            ..Section::steel(length)
        }
    }

    /// 5 in heavy-weight drill pipe (3 in bore), steel.
    pub fn heavy_weight(length: f64) -> Section {
        Section {
            length,
            od: 5.0 * INCH,
            id: 3.0 * INCH,
            ..Section::steel(length)
        }
    }

    /// 6.75 in drill collars (2.8125 in bore), steel.
    pub fn collars(length: f64) -> Section {
        Section {
            length,
            od: 6.75 * INCH,
            id: 2.8125 * INCH,
            ..Section::steel(length)
        }
    }

    fn steel(length: f64) -> Section {
        let p = Params::default();
        Section {
            length,
            od: 0.0,
            id: 0.0,
            young: 210e9,
            shear: 79.3e9,
            density: 7850.0,
            tau_axial: p.c_a / p.k_a,
            tau_torsional: p.c_t / p.k_t,
            mud_axial: 0.0,
            mud_torsional: 0.0,
        }
    }
}

/// One inch, m.
pub const INCH: f64 = 0.0254;

/// Equivalent lumped values of the whole string (Appendix B's m, J, k_a, k_t, c_a, c_t).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Lumped {
    /// Mass, kg.
    pub m: f64,
    /// Moment of inertia, kg m^2.
    pub j: f64,
    /// Axial stiffness, N/m.
    pub k_a: f64,
    /// Torsional stiffness, N m/rad.
    pub k_t: f64,
    /// Axial damping (relative to the hook), N s/m.
    pub c_a: f64,
    /// Torsional damping (relative to the top drive), N m s/rad.
    pub c_t: f64,
}

/// What the elements are built from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Build {
    /// Equivalent lumped values split into n equal elements: masses m/n, springs n k and
    /// dampers n c in series (the same static stiffness and the same damping time c/k).
    Lumped(Lumped),
    /// Sections from the top drive down to the bit, cut into n elements of equal length.
    Sections(Vec<Section>),
}

/// How the hook is driven (the core's `axial_drive`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum AxialDrive {
    /// The hook moves at the hook speed v0 (imposed ROP); W0 acts at the bit.
    #[default]
    HookSpeed,
    /// The hook load is held (imposed WOB): the hook follows the top node, so the top
    /// spring keeps its stretch and its damper carries nothing, and the bit carries W0 in
    /// steady drilling. The hook-speed input is not used; `Start::v0` is the nodes' speed
    /// of a steady start.
    HookLoad,
}

/// The initial state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Start {
    /// Steady drilling (every node at the nominal speeds, springs at the stretch that
    /// carries the bit's steady loads) or rest (springs relaxed, nothing moving).
    pub mode: StartMode,
    /// Nominal top-drive speed, rad/s.
    pub omega0: f64,
    /// Nominal hook speed, m/s.
    pub v0: f64,
    /// Nominal weight on bit W0, N.
    pub w0: f64,
    /// Rock's axial force on the bit in steady drilling, N (for the initial stretch).
    pub fz0: f64,
    /// Rock's torque on the bit in steady drilling, N m (for the initial twist).
    pub tb0: f64,
    /// Initial lateral offset of the bit, m.
    pub x0: f64,
    /// Initial lateral offset of the bit, m.
    pub y0: f64,
    /// Start perturbation of the bit node's speed at a steady start, rad/s (the core's
    /// `omega_kick`; states of snapshot format 2 read it as 0, the start they had).
    #[serde(deserialize_with = "kick_since_v3")]
    pub omega_kick: f64,
}

/// `omega_kick` came with snapshot format 3.
fn kick_since_v3<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    persist::field_since(d, 3, 0.0)
}

/// Everything that defines a string.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StringConfig {
    /// Number of elements, 1..=[`MAX_ELEMENTS`].
    pub n_elements: u32,
    /// Elements from lumped values or from sections.
    pub build: Build,
    /// Mass added at the bit node (bit, motor), kg.
    pub bit_mass: f64,
    /// Moment of inertia added at the bit node, kg m^2.
    pub bit_inertia: f64,
    /// Lateral stiffness at the bit node, N/m.
    pub k_lateral: f64,
    /// Lateral damping at the bit node, N s/m.
    pub c_lateral: f64,
    /// Mass of the bit node's lateral motion, kg; 0 takes the node's own mass. The lateral
    /// degree of freedom stands for the BHA's lateral mode, whose mass is not that of the
    /// axial node (and BitRock's collision damping assumes the paper's m).
    pub lateral_mass: f64,
    /// Internal time step, s.
    pub dt: f64,
    /// Hook drive.
    pub axial_drive: AxialDrive,
    /// Initial state.
    pub start: Start,
}

impl StringConfig {
    /// The string of [`super::Model`] for the core parameters `p`, split into `n` elements;
    /// with `n = 1` it is exactly that model's string.
    pub fn from_params(p: &Params, n: u32) -> StringConfig {
        let (_, fz0, tb0) = super::bitrock::steady_drilling(p);
        let steady = p.start == StartMode::Steady && p.omega0 > 0.0;
        StringConfig {
            n_elements: n,
            build: Build::Lumped(Lumped {
                m: p.m,
                j: p.j,
                k_a: p.k_a,
                k_t: p.k_t,
                c_a: p.c_a,
                c_t: p.c_t,
            }),
            bit_mass: 0.0,
            bit_inertia: 0.0,
            k_lateral: p.k_b,
            c_lateral: p.c_b,
            lateral_mass: p.m,
            dt: p.dt,
            axial_drive: match p.axial_drive {
                super::AxialDrive::Rop => AxialDrive::HookSpeed,
                super::AxialDrive::Wob => AxialDrive::HookLoad,
            },
            start: Start {
                mode: if steady {
                    StartMode::Steady
                } else {
                    StartMode::Rest
                },
                omega0: p.omega0,
                v0: super::bitrock::steady_rop(p),
                w0: p.w0,
                fz0,
                tb0,
                x0: if p.model == super::ModelKind::Rgd {
                    0.0
                } else {
                    p.x0
                },
                y0: if p.model == super::ModelKind::Rgd {
                    0.0
                } else {
                    p.y0
                },
                omega_kick: p.omega_kick,
            },
        }
    }

    /// A string of sections with the core's bit, lateral values and start for the rest.
    pub fn from_sections(p: &Params, sections: Vec<Section>, n: u32) -> StringConfig {
        StringConfig {
            build: Build::Sections(sections),
            ..StringConfig::from_params(p, n)
        }
    }

    /// Checks every value; the message names the value in the user's terms.
    pub fn validate(&self) -> Result<(), DrillStringError> {
        let bad = |name: String, value: f64, rule: &'static str| {
            Err(DrillStringError::Param { name, value, rule })
        };
        if !(1..=MAX_ELEMENTS).contains(&self.n_elements) {
            return bad(
                "n_elements".into(),
                self.n_elements as f64,
                "must be between 1 and 10000",
            );
        }
        let positive = |name: &str, v: f64| -> Result<(), DrillStringError> {
            if !(v.is_finite() && v > 0.0) {
                return bad(name.into(), v, "must be a finite number greater than zero");
            }
            Ok(())
        };
        let non_negative = |name: &str, v: f64| -> Result<(), DrillStringError> {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name.into(), v, "must be a finite number, zero or more");
            }
            Ok(())
        };
        let finite = |name: &str, v: f64| -> Result<(), DrillStringError> {
            if !v.is_finite() {
                return bad(name.into(), v, "must be a finite number");
            }
            Ok(())
        };
        match &self.build {
            Build::Lumped(l) => {
                positive("m", l.m)?;
                positive("j", l.j)?;
                positive("k_a", l.k_a)?;
                positive("k_t", l.k_t)?;
                non_negative("c_a", l.c_a)?;
                non_negative("c_t", l.c_t)?;
            }
            Build::Sections(s) => {
                if s.is_empty() || s.len() > MAX_SECTIONS {
                    return bad(
                        "sections".into(),
                        s.len() as f64,
                        "a string needs 1 to 64 sections",
                    );
                }
                for (i, sec) in s.iter().enumerate() {
                    let n = |f: &str| format!("section {} {f}", i + 1);
                    positive(&n("length (m)"), sec.length)?;
                    positive(&n("outer diameter (m)"), sec.od)?;
                    non_negative(&n("inner diameter (m)"), sec.id)?;
                    if sec.id >= sec.od {
                        return bad(
                            n("inner diameter (m)"),
                            sec.id,
                            "must be smaller than the outer diameter",
                        );
                    }
                    positive(&n("Young's modulus (Pa)"), sec.young)?;
                    positive(&n("shear modulus (Pa)"), sec.shear)?;
                    positive(&n("density (kg/m^3)"), sec.density)?;
                    non_negative(&n("axial damping time (s)"), sec.tau_axial)?;
                    non_negative(&n("torsional damping time (s)"), sec.tau_torsional)?;
                    non_negative(&n("axial mud damping (N s/m per m)"), sec.mud_axial)?;
                    non_negative(
                        &n("torsional mud damping (N m s/rad per m)"),
                        sec.mud_torsional,
                    )?;
                }
            }
        }
        non_negative("bit_mass", self.bit_mass)?;
        non_negative("bit_inertia", self.bit_inertia)?;
        non_negative("k_lateral", self.k_lateral)?;
        non_negative("c_lateral", self.c_lateral)?;
        non_negative("lateral_mass", self.lateral_mass)?;
        positive("dt", self.dt)?;
        if !(MIN_DT..=1.0).contains(&self.dt) {
            return bad(
                "dt".into(),
                self.dt,
                "must be at least 1e-8 s (the core's MIN_DT) and at most 1 s",
            );
        }
        let s = &self.start;
        for (name, v) in [
            ("omega0", s.omega0),
            ("v0", s.v0),
            ("w0", s.w0),
            ("fz0", s.fz0),
            ("tb0", s.tb0),
            ("x0", s.x0),
            ("y0", s.y0),
            ("omega_kick", s.omega_kick),
        ] {
            finite(name, v)?;
        }
        let kick = super::params::MAX_OMEGA_KICK;
        if s.omega_kick.abs() > kick {
            return bad(
                "omega_kick".into(),
                s.omega_kick,
                "must lie within -1..1 rad/s",
            );
        }
        Ok(())
    }
}

/// The elements: per node i = 1..=n (index i - 1) its mass and the spring above it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Elements {
    /// Node masses, kg.
    pub mass: Vec<f64>,
    /// Node moments of inertia, kg m^2.
    pub inertia: Vec<f64>,
    /// Axial stiffness of the spring above each node, N/m.
    pub k_a: Vec<f64>,
    /// Axial damping of the spring above each node, N s/m.
    pub c_a: Vec<f64>,
    /// Torsional stiffness of the spring above each node, N m/rad.
    pub k_t: Vec<f64>,
    /// Torsional damping of the spring above each node, N m s/rad.
    pub c_t: Vec<f64>,
    /// Axial damping of each node against the borehole, N s/m.
    pub mud_a: Vec<f64>,
    /// Torsional damping of each node against the borehole, N m s/rad.
    pub mud_t: Vec<f64>,
    /// Lateral mass of the bit node, kg.
    pub m_lateral: f64,
}

impl Elements {
    /// Builds the elements of a validated configuration.
    pub fn build(c: &StringConfig) -> Elements {
        let n = c.n_elements as usize;
        let mut e = Elements::default();
        match &c.build {
            Build::Lumped(l) => {
                let k = n as f64;
                e.mass = vec![l.m / k; n];
                e.inertia = vec![l.j / k; n];
                e.k_a = vec![l.k_a * k; n];
                e.c_a = vec![l.c_a * k; n];
                e.k_t = vec![l.k_t * k; n];
                e.c_t = vec![l.c_t * k; n];
                e.mud_a = vec![0.0; n];
                e.mud_t = vec![0.0; n];
            }
            Build::Sections(sections) => {
                // Each element integrates the sections it overlaps: its mass, inertia and
                // mud damping go half to each end node (the top drive takes the upper half
                // of the first), its compliances add in series.
                let total: f64 = sections.iter().map(|s| s.length).sum();
                let len = total / n as f64;
                let mut el_mass = vec![0.0; n];
                let mut el_inertia = vec![0.0; n];
                let mut el_mud_a = vec![0.0; n];
                let mut el_mud_t = vec![0.0; n];
                let mut flex_a = vec![0.0; n];
                let mut flex_t = vec![0.0; n];
                let mut tau_a = vec![0.0; n];
                let mut tau_t = vec![0.0; n];
                let mut top = 0.0;
                for s in sections {
                    let bottom = top + s.length;
                    let first = ((top / len).floor() as usize).min(n - 1);
                    for i in first..n {
                        let a = top.max(i as f64 * len);
                        // The last element reaches the bit whatever the rounding of n len.
                        let b = if i + 1 == n {
                            bottom
                        } else {
                            bottom.min((i + 1) as f64 * len)
                        };
                        if a >= bottom {
                            break;
                        }
                        if b <= a {
                            continue;
                        }
                        let l = b - a;
                        let (area, ip) = (s.area(), s.polar_moment());
                        el_mass[i] += s.density * area * l;
                        el_inertia[i] += s.density * ip * l;
                        el_mud_a[i] += s.mud_axial * l;
                        el_mud_t[i] += s.mud_torsional * l;
                        flex_a[i] += l / (s.young * area);
                        flex_t[i] += l / (s.shear * ip);
                        tau_a[i] += s.tau_axial * l / len;
                        tau_t[i] += s.tau_torsional * l / len;
                    }
                    top = bottom;
                }
                let half_to_nodes = |el: &[f64]| {
                    (0..n)
                        .map(|i| 0.5 * el[i] + if i + 1 < n { 0.5 * el[i + 1] } else { 0.0 })
                        .collect::<Vec<f64>>()
                };
                e.mass = half_to_nodes(&el_mass);
                e.inertia = half_to_nodes(&el_inertia);
                e.mud_a = half_to_nodes(&el_mud_a);
                e.mud_t = half_to_nodes(&el_mud_t);
                e.k_a = flex_a.iter().map(|f| 1.0 / f).collect();
                e.k_t = flex_t.iter().map(|f| 1.0 / f).collect();
                e.c_a = e.k_a.iter().zip(&tau_a).map(|(k, t)| k * t).collect();
                e.c_t = e.k_t.iter().zip(&tau_t).map(|(k, t)| k * t).collect();
            }
        }
        e.mass[n - 1] += c.bit_mass;
        e.inertia[n - 1] += c.bit_inertia;
        e.m_lateral = if c.lateral_mass > 0.0 {
            c.lateral_mass
        } else {
            e.mass[n - 1]
        };
        e
    }

    /// Number of nodes (elements).
    pub fn len(&self) -> usize {
        self.mass.len()
    }

    /// Whether there are no elements (never, once built).
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }

    /// Static axial stiffness of the whole string (springs in series), N/m.
    pub fn axial_stiffness(&self) -> f64 {
        1.0 / self.k_a.iter().map(|k| 1.0 / k).sum::<f64>()
    }

    /// Static torsional stiffness of the whole string, N m/rad.
    pub fn torsional_stiffness(&self) -> f64 {
        1.0 / self.k_t.iter().map(|k| 1.0 / k).sum::<f64>()
    }

    /// Largest stable explicit step of the axial, torsional and lateral chains, s.
    pub fn stable_step(&self) -> f64 {
        let axial = chain_stable_step(&self.mass, &self.k_a, &self.c_a, &self.mud_a);
        let torsional = chain_stable_step(&self.inertia, &self.k_t, &self.c_t, &self.mud_t);
        axial.min(torsional)
    }
}

/// Largest stable step (s) of the semi-implicit Euler scheme with explicit damping for a
/// mode of circular frequency `omega` (rad/s) and damping rate `a` = zeta omega (1/s).
///
/// For x'' + 2 a x' + omega^2 x = 0 one step maps (x, v) by a matrix of determinant
/// 1 - 2 a h and trace 2 - (omega h)^2 - 2 a h; both eigenvalues lie inside the unit circle
/// iff a h < 1 and (omega h)^2 + 4 a h < 4, that is h < 2 / (sqrt(omega^2 + a^2) + a) (the
/// first condition then holds too). Undamped: h < 2 / omega.
pub fn stable_step(omega: f64, a: f64) -> f64 {
    2.0 / ((omega * omega + a * a).sqrt() + a)
}

/// Stable step of a chain of masses `m` on springs `k` and dampers `c` (spring i above node
/// i, the top end fixed, the bottom free) with dampers `mud` to ground. The largest
/// eigenvalues of M^-1 K and M^-1 C are bounded by Gershgorin's discs (exact for one node);
/// the bound assumes the stiffest mode is also the most damped, as it is for
/// Kelvin-Voigt damping (C proportional to K).
fn chain_stable_step(m: &[f64], k: &[f64], c: &[f64], mud: &[f64]) -> f64 {
    let n = m.len();
    let mut w2: f64 = 0.0;
    let mut a2: f64 = 0.0;
    for i in 0..n {
        let below = |v: &[f64]| if i + 1 < n { v[i + 1] } else { 0.0 };
        let above = |v: &[f64]| if i > 0 { v[i] } else { 0.0 };
        // Row i of M^-1 K: diagonal (k_i + k_{i+1}) / m_i, off-diagonals k_i / m_i (not for
        // the top node, whose upper end is the imposed top drive) and k_{i+1} / m_i.
        w2 = w2.max((k[i] + below(k) + above(k) + below(k)) / m[i]);
        a2 = a2.max((c[i] + below(c) + above(c) + below(c) + mud[i]) / m[i]);
    }
    stable_step(w2.sqrt(), 0.5 * a2)
}

/// What the string refuses or where its step failed.
#[derive(Clone, Debug, PartialEq)]
pub enum DrillStringError {
    /// A configuration value is refused.
    Param {
        name: String,
        value: f64,
        rule: &'static str,
    },
    /// The stiffest element needs more than [`MAX_SUBSTEPS`] sub-steps per internal step.
    TooStiff {
        dt: f64,
        stable_step: f64,
        substeps: f64,
    },
    /// An input is not finite.
    BadInput { name: &'static str, value: f64 },
    /// A target time is not finite or lies in the past.
    BadTime { value: f64, now: f64 },
    /// The bit moved more than a metre beyond the static stretch from the hook: a bit
    /// bounce that grows without bound; the string was kept at `time`.
    AxialRunaway { time: f64, stretch: f64 },
    /// A call would take more internal steps than one call may.
    TooManySteps {
        duration: f64,
        dt: f64,
        substeps: u32,
    },
    /// The step produced a non-finite state; the string was kept at `time`.
    NonFinite { time: f64, variable: &'static str },
    /// At this time (a start time, a target, or a restored state's) the doubles are too far
    /// apart to resolve the step dt; nothing was changed.
    ClockResolution { time: f64, dt: f64 },
    /// A snapshot was refused.
    Snapshot(SnapshotError),
    /// The steady start (`start = 0`) puts the bit `stretch` (m) from the hook, beyond the
    /// `limit` (m) of the axial runaway rule, under the rock force `fz` (N) at the nominal
    /// speeds `omega0` (rad/s) and `v0` (m/s): the first step could only fail.
    SteadyStartOutOfReach {
        omega0: f64,
        v0: f64,
        fz: f64,
        stretch: f64,
        limit: f64,
    },
}

impl fmt::Display for DrillStringError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DrillStringError::Param { name, value, rule } => {
                write!(f, "drill-string parameter {name} = {} {rule}", Num(*value))
            }
            DrillStringError::TooStiff {
                dt,
                stable_step,
                substeps,
            } => write!(
                f,
                "the stiffest drill-string element needs steps of {stable_step:.3e} s, {:.0} sub-steps \
                 per internal step dt = {} s (at most {MAX_SUBSTEPS}): use fewer elements or a smaller dt",
                Num(*substeps),
                Num(*dt)
            ),
            DrillStringError::BadInput { name, value } => {
                write!(
                    f,
                    "drill-string input {name} = {} is not a finite number",
                    Num(*value)
                )
            }
            DrillStringError::BadTime { value, now } => write!(
                f,
                "target time {} s must be finite and not before the string's time {} s",
                Num(*value),
                Num(*now)
            ),
            DrillStringError::AxialRunaway { time, stretch } => write!(
                f,
                "at t = {} s the bit is {:.3} m from the hook, more than a metre beyond the \
                 static stretch: the bit bounce grows without bound (an unstable coupling? take smaller \
                 communication steps); the state was kept",
                Num(*time),
                Num(*stretch)
            ),
            DrillStringError::TooManySteps {
                duration,
                dt,
                substeps,
            } => write!(
                f,
                "advancing the drill string {} s at dt = {} s needs {:.4e} sub-steps ({substeps} per internal step), \
                 more than the {} one call may take (split it into shorter calls)",
                Num(*duration),
                Num(*dt),
                duration / dt * *substeps as f64,
                Num(MAX_STEPS_PER_CALL)
            ),
            DrillStringError::NonFinite { time, variable } => write!(
                f,
                "the drill-string step from t = {} s made {variable} non-finite; the state was kept",
                Num(*time)
            ),
            DrillStringError::ClockResolution { time, dt } => write!(
                f,
                "time {} s is too large for the drill string's dt = {} s: doubles there are {} s apart, \
                 more than {START_TIME_RESOLUTION} dt, so the clock cannot count the steps (use a start time nearer zero)",
                Num(*time),
                Num(*dt),
                Num(time_spacing(*time))
            ),
            DrillStringError::Snapshot(e) => e.fmt(f),
            DrillStringError::SteadyStartOutOfReach {
                omega0,
                v0,
                fz,
                stretch,
                limit,
            } => write!(
                f,
                "the drill string's steady start (start = 0) at omega0 = {} rad/s ({} r/min) and \
                 v0 = {} m/s ({} m/h) meets a rock force of {} N, which puts the bit {} m from \
                 the hook, beyond the {} m at which a step stops the run as an axial runaway, so \
                 no run could start: start from rest (start = 1), hold the hook load instead, or \
                 turn faster or lower the hook speed",
                Num(*omega0),
                short(omega0 / RPM),
                Num(*v0),
                short(v0 / M_PER_H),
                short(*fz),
                short(*stretch),
                short(*limit)
            ),
        }
    }
}

impl std::error::Error for DrillStringError {}

/// The interaction's static ranges at zero speed (BitRock.fmu's `T_static_min/max`,
/// `F_static_min/max`): the torque and axial force the rock can hold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StaticRanges {
    /// Torque the rock can hold, [min, max], N m.
    pub torque: [f64; 2],
    /// Axial force the rock can hold, [min, max], N.
    pub force: [f64; 2],
}

/// The bit's loads on the rock and the stick flags, as the interaction gives them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BitLoads {
    /// Lateral force of the bit on the rock, N.
    pub fx: f64,
    /// Lateral force of the bit on the rock, N.
    pub fy: f64,
    /// Axial force of the bit on the rock (weight on bit), N.
    pub fz: f64,
    /// Torque of the bit on the rock, N m.
    pub tb: f64,
    /// The rotation is held.
    pub held_rotation: bool,
    /// The axial motion is held.
    pub held_axial: bool,
    /// The static ranges, if the interaction gives them. With them the string applies the
    /// stick contract itself at every (sub-)step against its own drive at the bit; without
    /// them a held flag holds for the whole call and a speed reaching zero within a call is
    /// held for the rest of it.
    pub ranges: Option<StaticRanges>,
}

impl From<Loads> for BitLoads {
    fn from(l: Loads) -> Self {
        BitLoads {
            fx: l.fx,
            fy: l.fy,
            fz: l.fz,
            tb: l.tb,
            held_rotation: l.held_rotation,
            held_axial: l.held_axial,
            ranges: Some(StaticRanges {
                torque: l.torque_range,
                force: l.force_range,
            }),
        }
    }
}

impl BitLoads {
    /// The rock's loads on the bit node for one (sub-)step, at the bit's axial and angular
    /// speeds `vz`, `omega` and the string's drive `f_drive` (N), `t_drive` (N m) now;
    /// `latch` (rotation, axial) holds a motion when there are no static ranges.
    pub fn resolve(
        &self,
        vz: f64,
        omega: f64,
        f_drive: f64,
        t_drive: f64,
        latch: (bool, bool),
    ) -> NodeLoads {
        let (fz, held_axial, tb, held_rotation) = match &self.ranges {
            None => (self.fz, latch.1, self.tb, latch.0),
            Some(r) => {
                let (fz, ha) = stick_contract(vz, f_drive, self.fz, self.held_axial, r.force);
                let (tb, hr) =
                    stick_contract(omega, t_drive, self.tb, self.held_rotation, r.torque);
                (fz, ha, tb, hr)
            }
        };
        NodeLoads {
            f_drive,
            t_drive,
            fx: self.fx,
            fy: self.fy,
            fz,
            tb,
            held_rotation,
            held_axial,
        }
    }
}

/// BitRock's stick contract for one motion (rotation or axial) at speed `v` under the
/// string's drive `drive`, given the interaction's `load`, `held` flag and static `range`
/// (all from the last communication point): returns the rock's load and whether the
/// motion is held.
///
/// At zero speed with the drive within the range the motion is held and the rock takes the
/// drive. Otherwise the rock resists with its kinetic load in the direction of the motion
/// (for a bit at rest, the direction of the drive): the interaction's own load where it is
/// that one (not held, within the range, nearer the bound of that direction), else the
/// bound itself (which is what the law gives a moving bit). So a master that hands over
/// the loads one step late (Jacobi), or a communication step in which the drive leaves the
/// range, cannot push a bit at rest backward or keep a released bit held.
#[inline]
fn stick_contract(v: f64, drive: f64, load: f64, held: bool, range: [f64; 2]) -> (f64, bool) {
    let [lo, hi] = range;
    if v == 0.0 && lo <= drive && drive <= hi {
        return (drive, true);
    }
    let forward = if v != 0.0 { v > 0.0 } else { drive > hi };
    let (near, far) = if forward { (hi, lo) } else { (lo, hi) };
    let own = !held && lo <= load && load <= hi && (load - near).abs() <= (load - far).abs();
    (if own { load } else { near }, false)
}

/// Positions and speeds of every node, the bit's lateral motion and the top end.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StringState {
    /// Axial positions of nodes 1..=n, m (down; relative to the hook's start).
    pub z: Vec<f64>,
    /// Axial speeds, m/s.
    pub vz: Vec<f64>,
    /// Rotation angles, rad (relative to the top drive's start).
    pub theta: Vec<f64>,
    /// Angular speeds, rad/s.
    pub omega: Vec<f64>,
    /// Bit lateral position, m.
    pub x: f64,
    /// Bit lateral position, m.
    pub y: f64,
    /// Bit lateral velocity, m/s.
    pub vx: f64,
    /// Bit lateral velocity, m/s.
    pub vy: f64,
    /// Top-drive angle, rad.
    pub phi: f64,
    /// Hook position, m.
    pub z_hook: f64,
}

/// Energy that crossed the string's boundaries since the start, J.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyFlows {
    /// Work of the top drive and the hook on the string.
    pub top: f64,
    /// Work of the weight W0 on the bit.
    pub weight: f64,
    /// Work of the string on the rock (the bit's loads times the bit's speeds).
    pub rock: f64,
    /// Energy dissipated by the dampers.
    pub dissipated: f64,
}

/// The drill string: configuration, elements, state, inputs, clock.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DrillString {
    config: StringConfig,
    elements: Elements,
    state: StringState,
    inputs: Inputs,
    clock: Clock,
    /// Sub-steps per internal step dt.
    substeps: u32,
    flows: EnergyFlows,
    /// Scratch: net force and torque per node.
    #[serde(skip)]
    acc: Vec<[f64; 2]>,
    /// Scratch: the state before a step, restored if the step fails.
    #[serde(skip)]
    backup: StringState,
}

impl DrillString {
    /// A string at t = 0 in its initial state, with the nominal inputs.
    pub fn new(config: StringConfig) -> Result<DrillString, DrillStringError> {
        config.validate()?;
        let elements = Elements::build(&config);
        let substeps = substeps_for(&elements, config.dt)?;
        let n = elements.len();
        let s = config.start;
        let mut state = StringState {
            z: vec![0.0; n],
            vz: vec![0.0; n],
            theta: vec![0.0; n],
            omega: vec![0.0; n],
            x: s.x0,
            y: s.y0,
            ..StringState::default()
        };
        if s.mode == StartMode::Steady {
            // Every node at the nominal speeds; spring i carries the bit's load plus the
            // mud damping of the nodes below it.
            let (mut f, mut t) = (s.fz0 - s.w0, s.tb0);
            let mut springs = vec![(0.0, 0.0); n];
            for i in (0..n).rev() {
                f += elements.mud_a[i] * s.v0;
                t += elements.mud_t[i] * s.omega0;
                springs[i] = (f, t);
            }
            let (mut z, mut th) = (0.0, 0.0);
            for (i, (f, t)) in springs.iter().enumerate() {
                z -= f / elements.k_a[i];
                th -= t / elements.k_t[i];
                state.z[i] = z;
                state.theta[i] = th;
            }
            state.vz.fill(s.v0);
            state.omega.fill(s.omega0);
            // The start perturbation, at the bit as in the core.
            state.omega[n - 1] = s.omega0 + s.omega_kick;
            let (stretch, limit) = (z, runaway_stretch(s.w0, elements.axial_stiffness()));
            // (a NaN stretch is out of reach too)
            if stretch.is_nan() || stretch.abs() > limit {
                return Err(DrillStringError::SteadyStartOutOfReach {
                    omega0: s.omega0,
                    v0: s.v0,
                    fz: s.fz0,
                    stretch,
                    limit,
                });
            }
        }
        Ok(DrillString {
            inputs: Inputs::constant(s.omega0, s.v0, s.w0),
            config,
            elements,
            state,
            clock: Clock::default(),
            substeps,
            flows: EnergyFlows::default(),
            acc: vec![[0.0; 2]; n],
            backup: StringState::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &StringConfig {
        &self.config
    }

    /// The elements.
    pub fn elements(&self) -> &Elements {
        &self.elements
    }

    /// The state.
    pub fn state(&self) -> &StringState {
        &self.state
    }

    /// Sub-steps per internal step.
    pub fn substeps(&self) -> u32 {
        self.substeps
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.clock.time(self.config.dt)
    }

    /// Sets the start time (before any step), s.
    pub fn set_start_time(&mut self, t: f64) -> Result<(), DrillStringError> {
        if !t.is_finite() {
            return Err(DrillStringError::BadTime {
                value: t,
                now: self.time(),
            });
        }
        if !resolves_step(t, self.config.dt) {
            return Err(DrillStringError::ClockResolution {
                time: t,
                dt: self.config.dt,
            });
        }
        self.clock = Clock {
            start: t,
            steps: 0,
            extra: 0.0,
        };
        self.inputs.t_ref = t;
        Ok(())
    }

    /// Current inputs.
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// Sets constant top-drive speed (rad/s), hook speed (m/s) and weight on bit (N).
    pub fn set_inputs(&mut self, omega0: f64, v0: f64, w0: f64) -> Result<(), DrillStringError> {
        self.set_inputs_with_rates(omega0, v0, w0, [0.0; 3])
    }

    /// Sets inputs that vary linearly from now on with the given rates (per second).
    pub fn set_inputs_with_rates(
        &mut self,
        omega0: f64,
        v0: f64,
        w0: f64,
        rates: [f64; 3],
    ) -> Result<(), DrillStringError> {
        self.inputs = Inputs::with_rates(omega0, v0, w0, rates, self.time())
            .map_err(|(name, value)| DrillStringError::BadInput { name, value })?;
        Ok(())
    }

    /// The bit's kinematics (the bottom node), for the interaction's inputs.
    pub fn bit(&self) -> Kinematics {
        let s = &self.state;
        let b = s.z.len() - 1;
        Kinematics {
            x: s.x,
            y: s.y,
            z: s.z[b],
            theta: s.theta[b],
            vx: s.vx,
            vy: s.vy,
            vz: s.vz[b],
            omega: s.omega[b],
        }
    }

    /// Hook speed at time t under the axial drive, m/s (with the held hook load, the top
    /// node's speed).
    #[inline]
    fn hook_speed(&self, t: f64) -> f64 {
        match self.config.axial_drive {
            AxialDrive::HookSpeed => self.inputs.at(t).1,
            AxialDrive::HookLoad => self.state.vz[0],
        }
    }

    /// Axial force (N, down) and torque (N m) that the string applies to the bit now,
    /// everything but the rock: the interaction's `F_drive`, `T_drive`.
    pub fn bit_drive(&self) -> (f64, f64) {
        let t = self.time();
        let (omega0, _, w0) = self.inputs.at(t);
        let v0 = self.hook_speed(t);
        self.drive_at_bit(omega0, v0, w0)
    }

    fn drive_at_bit(&self, omega0: f64, v0: f64, w0: f64) -> (f64, f64) {
        let e = &self.elements;
        let s = &self.state;
        let b = s.z.len() - 1;
        let (z_up, v_up, th_up, om_up) = if b == 0 {
            (s.z_hook, v0, s.phi, omega0)
        } else {
            (s.z[b - 1], s.vz[b - 1], s.theta[b - 1], s.omega[b - 1])
        };
        // Written as the core writes Eq. 1 so that one element rounds the same way.
        let f =
            w0 - e.c_a[b] * (s.vz[b] - v_up) - e.k_a[b] * (s.z[b] - z_up) - e.mud_a[b] * s.vz[b];
        let t = -e.c_t[b] * (s.omega[b] - om_up)
            - e.k_t[b] * (s.theta[b] - th_up)
            - e.mud_t[b] * s.omega[b];
        (f, t)
    }

    /// Torque the string takes from the top drive, N m.
    pub fn top_torque(&self) -> f64 {
        let (omega0, _, _) = self.inputs.at(self.time());
        let e = &self.elements;
        let s = &self.state;
        e.k_t[0] * (s.phi - s.theta[0]) + e.c_t[0] * (omega0 - s.omega[0])
    }

    /// Axial force of the first spring on the hook, N (positive: the string pulls the hook
    /// down).
    pub fn hook_force(&self) -> f64 {
        let v0 = self.hook_speed(self.time());
        let e = &self.elements;
        let s = &self.state;
        e.k_a[0] * (s.z[0] - s.z_hook) + e.c_a[0] * (s.vz[0] - v0)
    }

    /// Kinetic plus elastic energy of the string, J.
    pub fn stored_energy(&self) -> f64 {
        let e = &self.elements;
        let s = &self.state;
        let mut energy = 0.5 * e.m_lateral * (s.vx * s.vx + s.vy * s.vy)
            + 0.5 * self.config.k_lateral * (s.x * s.x + s.y * s.y);
        for i in 0..e.len() {
            let (z_up, th_up) = if i == 0 {
                (s.z_hook, s.phi)
            } else {
                (s.z[i - 1], s.theta[i - 1])
            };
            let (dz, dth) = (s.z[i] - z_up, s.theta[i] - th_up);
            energy += 0.5 * e.mass[i] * s.vz[i] * s.vz[i]
                + 0.5 * e.inertia[i] * s.omega[i] * s.omega[i]
                + 0.5 * e.k_a[i] * dz * dz
                + 0.5 * e.k_t[i] * dth * dth;
        }
        energy
    }

    /// Energy flows since the start.
    pub fn energy_flows(&self) -> EnergyFlows {
        self.flows
    }

    /// Steps to `t_end` (s) with the bit's loads held: whole internal steps, then one
    /// partial step for a remainder longer than a millionth of a step. On error the string
    /// is left at the last completed step.
    pub fn advance_to(&mut self, t_end: f64, loads: &BitLoads) -> Result<(), DrillStringError> {
        let now = self.time();
        if !t_end.is_finite() || t_end < now - 1e-9 * now.abs().max(1.0) {
            return Err(DrillStringError::BadTime { value: t_end, now });
        }
        for (name, value) in [
            ("Fx", loads.fx),
            ("Fy", loads.fy),
            ("Fz", loads.fz),
            ("TOB", loads.tb),
        ] {
            if !value.is_finite() {
                return Err(DrillStringError::BadInput { name, value });
            }
        }
        let dt = self.config.dt;
        let tol = 1e-6 * dt;
        // Each internal step is `substeps` sub-steps of the string: bound the work, not the
        // count of internal steps alone.
        if (t_end - now) / dt * self.substeps as f64 > MAX_STEPS_PER_CALL {
            return Err(DrillStringError::TooManySteps {
                duration: t_end - now,
                dt,
                substeps: self.substeps,
            });
        }
        // The loop counts time in doubles: where they cannot resolve dt it would not end.
        if !resolves_step(t_end, dt) {
            return Err(DrillStringError::ClockResolution { time: t_end, dt });
        }
        let mut held = (loads.held_rotation, loads.held_axial);
        while self.time() + dt <= t_end + tol {
            self.step_by(dt, self.substeps, loads, &mut held)?;
            self.clock.steps += 1;
        }
        let rest = t_end - self.time();
        if rest > tol {
            let k = ((rest / dt) * self.substeps as f64).ceil().max(1.0) as u32;
            self.step_by(rest, k.min(self.substeps), loads, &mut held)?;
            self.clock.extra += rest;
        }
        Ok(())
    }

    /// One internal step of length `dt` with the bit's loads (the core's `Model::step`).
    pub fn step(&mut self, loads: &BitLoads) -> Result<(), DrillStringError> {
        let mut held = (loads.held_rotation, loads.held_axial);
        self.step_by(self.config.dt, self.substeps, loads, &mut held)?;
        self.clock.steps += 1;
        Ok(())
    }

    /// Advances by `h` in `k` equal sub-steps; `held` (rotation, axial) is updated when a
    /// bit speed stops at zero. The state changes only if every sub-step stays finite.
    fn step_by(
        &mut self,
        h: f64,
        k: u32,
        loads: &BitLoads,
        held: &mut (bool, bool),
    ) -> Result<(), DrillStringError> {
        let t0 = self.time();
        self.backup.clone_from(&self.state);
        let (flows, mut latch) = (self.flows, *held);
        let hs = h / k as f64;
        for j in 0..k {
            substep(
                &self.elements,
                &self.config,
                &self.inputs,
                &mut self.state,
                &mut self.flows,
                &mut self.acc,
                t0 + j as f64 * hs,
                hs,
                loads,
                &mut latch,
            );
        }
        if let Some(variable) = first_non_finite(&self.state) {
            std::mem::swap(&mut self.state, &mut self.backup);
            self.flows = flows;
            return Err(DrillStringError::NonFinite { time: t0, variable });
        }
        // The core's axial runaway rule (a bit bounce that grows without bound, as an
        // unstable coupling makes it): the bit more than a metre beyond the static stretch
        // under W0 from the hook.
        let stretch = self.state.z[self.state.z.len() - 1] - self.state.z_hook;
        if stretch.abs() > 1.0 {
            let w0 = self.inputs.at(t0 + h).2;
            if stretch.abs() > runaway_stretch(w0, self.elements.axial_stiffness()) {
                std::mem::swap(&mut self.state, &mut self.backup);
                self.flows = flows;
                return Err(DrillStringError::AxialRunaway { time: t0, stretch });
            }
        }
        *held = latch;
        Ok(())
    }

    /// Bytes held by the string.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<DrillString>() + 12 * self.elements.len() * 8
    }

    /// The whole state as a versioned snapshot.
    pub fn save_state(&self) -> Vec<u8> {
        persist::encode(SnapshotKind::DrillString, self)
    }

    /// A string from a snapshot made by [`DrillString::save_state`]; the configuration is
    /// validated again and the element arrays checked against it.
    pub fn load_state(bytes: &[u8]) -> Result<DrillString, DrillStringError> {
        let d: DrillString = persist::decode(SnapshotKind::DrillString, bytes)
            .map_err(DrillStringError::Snapshot)?;
        d.config.validate()?;
        let rebuilt = Elements::build(&d.config);
        let n = rebuilt.len();
        let s = &d.state;
        if rebuilt != d.elements
            || [s.z.len(), s.vz.len(), s.theta.len(), s.omega.len()] != [n; 4]
            || substeps_for(&rebuilt, d.config.dt)? != d.substeps
        {
            return Err(DrillStringError::Snapshot(SnapshotError::Invalid(
                "the drill-string state does not match its configuration".into(),
            )));
        }
        d.check_values()?;
        let mut d = d;
        d.acc = vec![[0.0; 2]; n];
        Ok(d)
    }

    /// Checks a restored string's state, inputs, clock and energy flows: every value
    /// finite, the time past the last whole step not negative, the clock able to count
    /// steps of dt.
    fn check_values(&self) -> Result<(), DrillStringError> {
        let invalid = |m: String| DrillStringError::Snapshot(SnapshotError::Invalid(m));
        let s = &self.state;
        let (i, f, c) = (&self.inputs, &self.flows, &self.clock);
        let scalars = [
            ("bit x", s.x),
            ("bit y", s.y),
            ("bit vx", s.vx),
            ("bit vy", s.vy),
            ("top-drive angle", s.phi),
            ("hook position", s.z_hook),
            ("input omega0", i.omega0),
            ("input v0", i.v0),
            ("input w0", i.w0),
            ("input omega0 rate", i.rates[0]),
            ("input v0 rate", i.rates[1]),
            ("input w0 rate", i.rates[2]),
            ("input reference time", i.t_ref),
            ("top-drive work", f.top),
            ("weight work", f.weight),
            ("rock work", f.rock),
            ("dissipated energy", f.dissipated),
            ("start time", c.start),
            ("partial steps", c.extra),
            ("time", self.time()),
        ];
        if let Some((name, v)) = scalars.iter().find(|(_, v)| !v.is_finite()) {
            return Err(invalid(format!(
                "drill-string {name} is {v}, not a finite number"
            )));
        }
        for (name, v) in [
            ("z", &s.z),
            ("vz", &s.vz),
            ("theta", &s.theta),
            ("omega", &s.omega),
        ] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(invalid(format!(
                    "drill-string node {} {name} is {}, not a finite number",
                    k + 1,
                    v[k]
                )));
            }
        }
        if c.extra < 0.0 {
            return Err(invalid(format!(
                "drill-string time past the last whole step {} s is negative",
                c.extra
            )));
        }
        let dt = self.config.dt;
        if !(resolves_step(self.time(), dt) && resolves_step(c.steps as f64 * dt, dt)) {
            return Err(DrillStringError::ClockResolution {
                time: self.time(),
                dt,
            });
        }
        Ok(())
    }
}

/// Sub-steps per internal step `dt` that keep the scheme stable.
fn substeps_for(e: &Elements, dt: f64) -> Result<u32, DrillStringError> {
    let stable = STABILITY_MARGIN * e.stable_step();
    let k = (dt / stable).ceil().max(1.0);
    if k.is_nan() || k > MAX_SUBSTEPS as f64 {
        return Err(DrillStringError::TooStiff {
            dt,
            stable_step: stable,
            substeps: k,
        });
    }
    Ok(k as u32)
}

/// One sub-step of length h from time t: velocities from the forces at the start, then
/// positions from the new velocities (semi-implicit Euler). `acc` is scratch (two values
/// per node).
#[allow(clippy::too_many_arguments)]
fn substep(
    e: &Elements,
    c: &StringConfig,
    inputs: &Inputs,
    s: &mut StringState,
    flows: &mut EnergyFlows,
    acc: &mut [[f64; 2]],
    t: f64,
    h: f64,
    loads: &BitLoads,
    held: &mut (bool, bool),
) {
    let n = e.len();
    let b = n - 1;
    let (om_a, v_a, w0) = inputs.at(t);
    let (om_b, v_b, _) = inputs.at(t + h);
    let (v_a, v_b) = match c.axial_drive {
        AxialDrive::HookSpeed => (v_a, v_b),
        AxialDrive::HookLoad => (s.vz[0], s.vz[0]),
    };
    let z_top = s.z[0];
    let mut dissipated = 0.0;
    // Net force and torque on each node from the state at the start of the sub-step, from
    // the bit up, so that each spring is evaluated once: spring i pushes node i down (turns
    // it forward) by (f, tq) and node i - 1 by the opposite.
    let mut below = (0.0, 0.0);
    let mut top = (0.0, 0.0);
    for i in (0..n).rev() {
        let (z_up, v_up, th_up, om_up) = if i == 0 {
            (s.z_hook, v_a, s.phi, om_a)
        } else {
            (s.z[i - 1], s.vz[i - 1], s.theta[i - 1], s.omega[i - 1])
        };
        let (dv, dw) = (s.vz[i] - v_up, s.omega[i] - om_up);
        dissipated += e.c_a[i] * dv * dv + e.c_t[i] * dw * dw;
        dissipated += e.mud_a[i] * s.vz[i] * s.vz[i] + e.mud_t[i] * s.omega[i] * s.omega[i];
        if i == b {
            // The bit node, written as the core writes Eq. 1 so that one element rounds
            // the same way (W0 acts here).
            acc[i] = [
                w0 - e.c_a[i] * dv - e.k_a[i] * (s.z[i] - z_up) - e.mud_a[i] * s.vz[i],
                -e.c_t[i] * dw - e.k_t[i] * (s.theta[i] - th_up) - e.mud_t[i] * s.omega[i],
            ];
            below = (
                -e.c_a[i] * dv - e.k_a[i] * (s.z[i] - z_up),
                -e.c_t[i] * dw - e.k_t[i] * (s.theta[i] - th_up),
            );
        } else {
            let f = -e.c_a[i] * dv - e.k_a[i] * (s.z[i] - z_up);
            let tq = -e.c_t[i] * dw - e.k_t[i] * (s.theta[i] - th_up);
            acc[i] = [
                f - below.0 - e.mud_a[i] * s.vz[i],
                tq - below.1 - e.mud_t[i] * s.omega[i],
            ];
            below = (f, tq);
        }
        if i == 0 {
            top = below;
        }
    }
    let (old_vz, old_om, old_vx, old_vy) = (s.vz[b], s.omega[b], s.vx, s.vy);
    for (i, a) in acc.iter().enumerate().take(b) {
        s.vz[i] += h * (a[0] / e.mass[i]);
        s.omega[i] += h * (a[1] / e.inertia[i]);
    }
    // The bit: the rock's loads resolved against the stick contract, then the step shared
    // with the core's single element.
    let k0 = Kinematics {
        x: s.x,
        y: s.y,
        z: s.z[b],
        theta: s.theta[b],
        vx: old_vx,
        vy: old_vy,
        vz: old_vz,
        omega: old_om,
    };
    let rock = loads.resolve(old_vz, old_om, acc[b][0], acc[b][1], *held);
    let node = BitNode {
        mass: e.mass[b],
        inertia: e.inertia[b],
        lateral: Some(LateralSupport {
            k: c.k_lateral,
            c: c.c_lateral,
            mass: e.m_lateral,
        }),
    };
    let k1 = bit_node::step(&k0, &node, &rock, h);
    (s.x, s.y, s.vx, s.vy) = (k1.x, k1.y, k1.vx, k1.vy);
    (s.z[b], s.theta[b], s.vz[b], s.omega[b]) = (k1.z, k1.theta, k1.vz, k1.omega);
    if loads.ranges.is_none() {
        // Without static ranges a speed that reaches zero stays held for the call.
        held.1 |= k1.vz == 0.0 && old_vz != 0.0;
        held.0 |= k1.omega == 0.0 && old_om != 0.0;
    }
    dissipated += c.c_lateral * (old_vx * old_vx + old_vy * old_vy);
    for i in 0..b {
        s.z[i] += h * s.vz[i];
        s.theta[i] += h * s.omega[i];
    }
    s.phi += 0.5 * h * (om_a + om_b);
    let (v_a, v_b) = match c.axial_drive {
        AxialDrive::HookSpeed => {
            s.z_hook += 0.5 * h * (v_a + v_b);
            (v_a, v_b)
        }
        AxialDrive::HookLoad => {
            // The hook follows the top node: the top spring keeps its stretch.
            s.z_hook += s.z[0] - z_top;
            let v = (s.z[0] - z_top) / h;
            (v, v)
        }
    };
    // Energy over the sub-step, with the mean speeds of the top end and of the bit.
    flows.top += h * (top.0 * 0.5 * (v_a + v_b) + top.1 * 0.5 * (om_a + om_b));
    let (vz_mid, om_mid) = (0.5 * (old_vz + s.vz[b]), 0.5 * (old_om + s.omega[b]));
    let (vx_mid, vy_mid) = (0.5 * (old_vx + s.vx), 0.5 * (old_vy + s.vy));
    flows.weight += h * w0 * vz_mid;
    flows.rock += h * (rock.fz * vz_mid + rock.tb * om_mid + rock.fx * vx_mid + rock.fy * vy_mid);
    flows.dissipated += h * dissipated;
}

fn first_non_finite(s: &StringState) -> Option<&'static str> {
    let scalars = [
        ("x", s.x),
        ("y", s.y),
        ("vx", s.vx),
        ("vy", s.vy),
        ("top-drive angle", s.phi),
        ("hook position", s.z_hook),
    ];
    if let Some((name, _)) = scalars.iter().find(|(_, v)| !v.is_finite()) {
        return Some(name);
    }
    let arrays: [(&'static str, &Vec<f64>); 4] = [
        ("z", &s.z),
        ("vz", &s.vz),
        ("theta", &s.theta),
        ("omega", &s.omega),
    ];
    arrays
        .iter()
        .find(|(_, v)| v.iter().any(|x| !x.is_finite()))
        .map(|(name, _)| *name)
}
