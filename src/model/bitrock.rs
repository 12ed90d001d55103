//! The bit-rock interaction with its cutting history: depths of cut from the histories,
//! forces from the law, and the commit of an accepted step.
//!
//! This is what BitRock.fmu and the C API's bit-rock handle wrap for a drill-string model
//! that owns the bit's motion; [`crate::model::Model`] composes it with the lumped string.
//! [`BitRock::commit`] is the one stepping rule of all three: it records the motion, gives
//! the interaction at the new position and counts the lateral contact events, so that the
//! model, BitRock.fmu and the C handle count the same events for the same motion.

use super::blades::BladeLayout;
use super::contact::{AxialBlade, Contact, FaceLaw, Kinematics, Law, penalty_damping};
use super::delay::DelayLine;
use super::lateral::LateralHistory;
use super::nodes::{AngleGrid, MAX_NODE};
use super::num::Num;
use super::params::{AxialDrive, MAX_BLADES, ModelKind, Params, StartMode};
use super::profile::AxialProfile;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// The axial history of the model in use.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum AxialHistory {
    /// DBTD: the axial cutting profile U(Phi).
    Profile(AxialProfile),
    /// RGD: the single delay line.
    Delay(DelayLine),
}

/// Largest rotation one commit may record, rad: one revolution. A commit walks every
/// angle node the bit crosses, so its cost grows with the rotation; a drill-string
/// model turns the bit by a small fraction of a blade spacing per step (at 300 r/min and
/// 10 ms, 0.3 rad), and a jump of more than a revolution is a broken or unstable input,
/// refused before anything is recorded.
pub const MAX_COMMIT_ROTATION: f64 = TAU;

/// Lateral depth above which a blade out of contact comes into contact, m. It stays in
/// contact until its depth falls to zero or below (hysteresis: grazing does not count).
pub const CONTACT_THRESHOLD: f64 = 1e-6;

/// Blades in lateral contact (bit i for blade i) at the interaction `c`, given those in
/// contact before: a blade enters above [`CONTACT_THRESHOLD`] and stays in while its depth
/// is positive. Applying it twice to the same interaction changes nothing.
pub fn lateral_contacts(c: &Contact, before: u32) -> u32 {
    match c.n {
        // (the default count, the loop unrolled)
        4 => contacts_of(&c.d_l[..4], before),
        n => contacts_of(&c.d_l[..n.min(MAX_BLADES)], before),
    }
}

/// [`lateral_contacts`] of the lateral depths `d_l` (m).
#[inline(always)]
fn contacts_of(d_l: &[f64], before: u32) -> u32 {
    let mut mask = 0;
    for (i, &d) in d_l.iter().enumerate() {
        let was = (before >> i) & 1 != 0;
        mask |= u32::from(d > CONTACT_THRESHOLD || (was && d > 0.0)) << i;
    }
    mask
}

// The contact mask holds one bit per blade.
const _: () = assert!(MAX_BLADES <= u32::BITS as usize);

/// Why a motion cannot be committed into the history. Nothing was recorded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CommitError {
    /// A kinematic value is not finite.
    NotFinite {
        /// Which value.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The rotation angle lies beyond the range of the angle grid, rad.
    AngleOutOfRange {
        /// The angle, rad.
        theta: f64,
        /// The largest magnitude accepted, rad.
        max: f64,
    },
    /// The rotation of one commit exceeds [`MAX_COMMIT_ROTATION`].
    JumpTooLarge {
        /// Rotation from the committed angle to the new one, rad.
        rotation: f64,
    },
    /// The bit centre lies more than half the bit radius off the hole axis.
    OffCentre {
        /// Offset of the new centre, m.
        offset: f64,
        /// Half the bit radius, m.
        max: f64,
    },
}

impl std::fmt::Display for CommitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            CommitError::NotFinite { name, value } => {
                write!(f, "{name} = {} is not a finite number", Num(value))
            }
            CommitError::AngleOutOfRange { theta, max } => write!(
                f,
                "rotation angle theta = {} rad is beyond the {max:e} rad the history can index",
                Num(theta)
            ),
            CommitError::JumpTooLarge { rotation } => write!(
                f,
                "a rotation of {} rad in one step is too large to commit: the largest \
                 is one revolution ({MAX_COMMIT_ROTATION} rad); take smaller steps",
                Num(rotation)
            ),
            CommitError::OffCentre { offset, max } => write!(
                f,
                "the bit centre is {} m off the hole axis, more than half the bit radius ({max} m)",
                Num(offset)
            ),
        }
    }
}

impl std::error::Error for CommitError {}

/// Bit-rock interaction state: parameters and every history buffer.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BitRock {
    params: Params,
    axial: AxialHistory,
    lateral: Option<LateralHistory>,
    /// Lateral contact events committed so far: a blade out of contact coming into
    /// contact (see [`lateral_contacts`]). Snapshot format 4 on (a model kept it before).
    #[serde(deserialize_with = "events_since_v4")]
    contact_events: u64,
    /// Blades in lateral contact at the committed position (bit i for blade i).
    #[serde(deserialize_with = "mask_since_v4")]
    in_contact: u32,
    /// Blade offsets (cos, sin)(theta_i), derived.
    #[serde(skip)]
    offsets: Vec<[f64; 2]>,
    /// Blade angles theta_i as the lateral queries add them to theta, rad (derived).
    #[serde(skip)]
    phis: Vec<f64>,
    /// Where the blades sit (derived from the parameters).
    #[serde(skip)]
    layout: BladeLayout,
    /// The law of the parameters, its penalty damping included (derived).
    #[serde(skip)]
    law: Law,
    /// Largest rotation angle the grid can index, rad (derived; 0 until derived, which
    /// only sends [`BitRock::check_motion`] to its full test).
    #[serde(skip)]
    max_theta: f64,
}

/// Rock's axial force (N) and torque (N m) of steady drilling at the mean depth of cut `d`
/// (m) per blade: Eq. 2 and Eq. 8 without vibration, the penalty of Eq. 9 beyond `d_ac`.
/// Each blade cuts the advance over its leading gap, `d` times the gap in blade spacings.
fn steady_loads(p: &Params, d: f64) -> (f64, f64) {
    let one = |d: f64| {
        let cut = d.min(p.d_ac);
        let la = (p.kappa * d).min(p.l_am);
        let fz = p.zeta * p.eps * p.r * cut + p.r * la * p.sigma + p.k_p * (d - p.d_ac).max(0.0);
        let tb = 0.5 * p.eps * p.r * p.r * cut + 0.5 * p.gamma * p.mu * p.sigma * la * p.r * p.r;
        (fz, tb)
    };
    let layout = BladeLayout::of(p);
    if layout.is_equal() {
        let n = p.n_blades as f64;
        let (fz, tb) = one(d);
        return (n * fz, n * tb);
    }
    (0..layout.n())
        .map(|i| one(d * layout.gap_in_spacings(i)))
        .fold((0.0, 0.0), |(f, t), (fi, ti)| (f + fi, t + ti))
}

/// Depth of cut per blade (m) at which steady drilling carries the axial force `w` (N): the
/// smallest d with F_z(d) >= w, found by bisection (F_z is continuous and non-decreasing).
fn depth_for_weight(p: &Params, w: f64) -> f64 {
    if w <= 0.0 {
        return 0.0;
    }
    let mut hi = p.d_ac + w / (p.n_blades as f64 * p.k_p);
    while steady_loads(p, hi).0 < w {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if steady_loads(p, mid).0 < w {
            lo = mid
        } else {
            hi = mid
        }
    }
    hi
}

fn events_since_v4<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    super::persist::field_since(d, 4, 0)
}

fn mask_since_v4<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    super::persist::field_since(d, 4, 0)
}

/// Steady (non-vibrating) drilling at the nominal inputs: mean depth of cut per blade (m;
/// blade i cuts it times its leading gap in blade spacings), the rock's axial force (N) and
/// torque (N m). With the imposed-ROP drive the depth follows
/// from v0, with the imposed-WOB drive from W0 (the rock then carries W0).
pub fn steady_drilling(p: &Params) -> (f64, f64, f64) {
    if p.omega0 <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let n = p.n_blades as f64;
    let d = match p.axial_drive {
        AxialDrive::Rop => TAU * p.v0 / (n * p.omega0),
        AxialDrive::Wob => depth_for_weight(p, p.w0),
    };
    let (fz, tb) = steady_loads(p, d);
    (d, fz, tb)
}

/// Axial speed of steady drilling at the nominal inputs, m/s: v0 with the imposed-ROP
/// drive, N d omega0 / (2 pi) for the depth that carries W0 with the imposed-WOB drive.
pub fn steady_rop(p: &Params) -> f64 {
    match p.axial_drive {
        AxialDrive::Rop => p.v0,
        AxialDrive::Wob => p.n_blades as f64 * steady_drilling(p).0 * p.omega0 / TAU,
    }
}

/// Why the parameters `p` cannot drive a bit-rock interaction on its own (BitRock.fmu, the
/// C API's bit-rock handle), if they cannot: the lateral stick is a rule of the bit's
/// motion, which the model that moves the bit applies; the interaction alone would ignore
/// it silently.
pub fn standalone_refusal(p: &Params) -> Option<String> {
    p.lateral_stick.then(|| {
        "parameter lateral_stick = 1 is a rule of the bit's motion, applied by the model that \
         moves the bit (DBTD.fmu, dbtd_model); the bit-rock interaction alone gives the penalty \
         wall of Eq. 9: set lateral_stick = 0"
            .to_string()
    })
}

impl BitRock {
    /// A bit-rock interaction whose history matches the start mode, with the bit at
    /// rotation angle `theta0` (rad) and axial position `z0` (m). Parameters are assumed
    /// validated.
    pub fn new(params: Params, theta0: f64, z0: f64) -> BitRock {
        let p = params;
        let grid = AngleGrid::new(p.angular_nodes, p.n_blades);
        let layout = BladeLayout::of(&p);
        let steady = p.start == StartMode::Steady && p.omega0 > 0.0;
        let v_steady = steady_rop(&p);
        // Axial position at which the bit stood when it was at rotation angle theta.
        let z_at = |theta: f64| {
            if steady {
                z0 - v_steady * (theta0 - theta) / p.omega0
            } else {
                z0
            }
        };
        let k0 = grid.floor(theta0);
        let axial = match p.model {
            ModelKind::Rgd => {
                AxialHistory::Delay(DelayLine::new(grid, layout.max_gap_nodes(), k0, |k| {
                    z_at(grid.angle(k))
                }))
            }
            ModelKind::Dbtd => {
                // Global node a was last crossed by the blade with the smallest rotation
                // since, at rotation angle theta0 minus that lag.
                let spacing = TAU / p.n_blades as f64;
                let angles: Vec<f64> = layout.nodes().iter().map(|&o| grid.angle(o)).collect();
                AxialProfile::new(grid, &layout, |a| {
                    let lag = if layout.is_equal() {
                        (theta0 - grid.angle(a)).rem_euclid(spacing)
                    } else {
                        let since = |t: f64| (theta0 + t - grid.angle(a)).rem_euclid(TAU);
                        angles
                            .iter()
                            .map(|&t| since(t))
                            .fold(f64::INFINITY, f64::min)
                    };
                    z_at(theta0 - lag)
                })
                .into()
            }
        };
        let lateral = (p.model == ModelKind::Dbtd && p.lateral_cutting)
            .then(|| LateralHistory::new(grid, &layout, p.r, p.regen_order, k0));
        let mut b = BitRock {
            params,
            axial,
            lateral,
            contact_events: 0,
            in_contact: 0,
            offsets: Vec::new(),
            phis: Vec::new(),
            layout,
            law: Law::default(),
            max_theta: 0.0,
        };
        b.derive_offsets();
        b
    }

    /// Recomputes the derived data after deserialization.
    pub fn rebuild(&mut self) {
        self.layout = BladeLayout::of(&self.params);
        self.derive_offsets();
        match &mut self.axial {
            AxialHistory::Delay(line) => line.rebuild(),
            AxialHistory::Profile(u) => u.rebuild(&self.layout),
        }
        if let Some(l) = &mut self.lateral {
            l.rebuild(&self.layout, self.params.regen_order);
        }
    }

    fn derive_offsets(&mut self) {
        self.law = Law::of(&self.params, penalty_damping(&self.params));
        self.max_theta = self.theta_range();
        let l = self.layout;
        let spacing = TAU / l.n() as f64;
        self.offsets = (0..l.n())
            .map(|i| {
                let (s, c) = l.angle(i).sin_cos();
                [c, s]
            })
            .collect();
        self.phis = (0..l.n())
            .map(|i| l.position_in_spacings(i) * spacing)
            .collect();
    }

    /// Where the blades sit.
    pub fn layout(&self) -> &BladeLayout {
        &self.layout
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Unit radial directions of the blades at rotation angle theta.
    #[inline]
    pub(crate) fn directions(&self, theta: f64, out: &mut [[f64; 2]; MAX_BLADES]) -> usize {
        let (s, c) = super::sincos::sin_cos(theta);
        let rotate = |(o, off): (&mut [f64; 2], &[f64; 2])| {
            *o = [c * off[0] - s * off[1], s * off[0] + c * off[1]];
        };
        match self.offsets.len() {
            // (the default count, the loop unrolled)
            4 => out.iter_mut().zip(&self.offsets[..4]).for_each(rotate),
            _ => out.iter_mut().zip(&self.offsets).for_each(rotate),
        }
        self.offsets.len()
    }

    /// Depths of cut and interaction at the state `kin`, without touching the history.
    pub fn evaluate(&self, kin: &Kinematics) -> Contact {
        let mut c = Contact::default();
        self.evaluate_into(kin, &mut c);
        c
    }

    /// [`Self::evaluate`] written into `out` in place (no copy of the 16-blade arrays):
    /// the result is the same whatever `out` held.
    #[inline]
    pub fn evaluate_into(&self, kin: &Kinematics, out: &mut Contact) {
        let n = self.offsets.len();
        if out.n != n {
            // Blades beyond n keep the values of an empty interaction.
            *out = Contact {
                n,
                d_l: [f64::NEG_INFINITY; MAX_BLADES],
                ..Contact::default()
            };
        }
        match &self.axial {
            AxialHistory::Delay(line) if self.layout.is_equal() => {
                self.rgd_into(kin, kin.z - line.delayed_z(kin.theta), out)
            }
            AxialHistory::Delay(line) => self.rgd_blades_into(kin, line, out),
            AxialHistory::Profile(u) => {
                let mut dirs = [[0.0; 2]; MAX_BLADES];
                self.directions(kin.theta, &mut dirs);
                u.depths(kin.theta, kin.z, &mut out.d_a[..n]);
                match &self.lateral {
                    Some(lat) => lat.depths(
                        [kin.x, kin.y],
                        kin.theta,
                        &dirs[..n],
                        &self.phis,
                        &mut out.d_l[..n],
                    ),
                    None => out.d_l[..n].fill(f64::NEG_INFINITY),
                }
                out.apply(&self.law, kin, &dirs[..n]);
            }
        }
    }

    /// RGD: every blade has the depth `d` and the bit does not move sideways, so the law is
    /// that of one blade times N, without lateral forces. `c` holds `n` blades.
    #[inline]
    fn rgd_into(&self, kin: &Kinematics, d: f64, c: &mut Contact) {
        let n = c.n;
        c.d_a[..n].fill(d);
        c.d_l[..n].fill(f64::NEG_INFINITY);
        c.pull[..n].fill(0.0);
        (c.f_fixed, c.f_cut, c.f_fric) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        c.set_face(&self.rgd_face(kin, d, n as f64));
    }

    /// The RGD law of `n` equally spaced blades at the common depth `d` (m) and the axial
    /// speed of `kin`: the one-blade law times n.
    #[inline(always)]
    fn rgd_face(&self, kin: &Kinematics, d: f64, n: f64) -> FaceLaw {
        FaceLaw::of_equal_blades(AxialBlade::of(&self.law, d, kin.vz), n)
    }

    /// The commit of the RGD kernel (RGD with equally spaced blades, see
    /// [`super::rgd_kernel`]): [`Self::commit_checked`] for a `contact` that already holds
    /// an RGD interaction of this bit (its lateral fields and blade count, which the RGD
    /// law never changes, are left as they are; the depths and the face law are
    /// written). `n` is the blade count as a factor, `guess` a guess of the delay line's
    /// node at `to` ([`DelayLine::delayed_z_guessed`]); returns the quotient that node is
    /// the floor of (NaN when there is no delay line).
    #[inline(always)]
    pub(crate) fn commit_rgd(
        &mut self,
        from: &Kinematics,
        to: &Kinematics,
        contact: &mut Contact,
        n: f64,
        guess: i64,
    ) -> f64 {
        let AxialHistory::Delay(line) = &mut self.axial else {
            self.commit_checked(from, to, contact);
            return f64::NAN;
        };
        line.commit(from.theta, to.theta, from.z, to.z);
        let (z_delayed, x) = line.delayed_z_guessed(to.theta, guess);
        let d = to.z - z_delayed;
        let face = self.rgd_face(to, d, n);
        match contact.n {
            // (the default count, without the loop's set-up)
            4 => contact.d_a[..4].fill(d),
            n => contact.d_a[..n.min(MAX_BLADES)].fill(d),
        }
        contact.set_face(&face);
        self.in_contact = 0;
        x
    }

    /// RGD with blade angles: blade i's depth is the advance over its own leading gap
    /// (per-blade delays), each blade with its own law, summed; no lateral forces.
    fn rgd_blades_into(&self, kin: &Kinematics, line: &DelayLine, c: &mut Contact) {
        let n = c.n;
        for i in 0..n {
            c.d_a[i] = kin.z - line.delayed_z_by(kin.theta, self.layout.gap(i));
        }
        c.d_l[..n].fill(f64::NEG_INFINITY);
        c.pull[..n].fill(0.0);
        (c.t_lat, c.f_fixed, c.f_cut, c.f_fric) = (0.0, [0.0; 2], [0.0; 2], [0.0; 2]);
        (c.fz_cut, c.fz_pen, c.fz_fric, c.t_cut, c.t_fric) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..n {
            if let Some(a) = AxialBlade::of(&self.law, c.d_a[i], kin.vz) {
                c.fz_cut += a.fz_cut;
                c.fz_pen += a.fz_pen;
                c.fz_fric += a.fz_fric;
                c.t_cut += a.t_cut;
                c.t_fric += a.t_fric;
            }
        }
    }

    /// Lateral depths by the brute-force scan (test oracle); minus infinity when lateral
    /// cutting is off.
    pub fn lateral_depths_brute(&self, kin: &Kinematics) -> [f64; MAX_BLADES] {
        let mut dirs = [[0.0; 2]; MAX_BLADES];
        let n = self.directions(kin.theta, &mut dirs);
        let mut d_l = [f64::NEG_INFINITY; MAX_BLADES];
        if let Some(lat) = &self.lateral {
            for i in 0..n {
                d_l[i] = lat.depth_brute([kin.x, kin.y], kin.theta, dirs[i], i);
            }
        }
        d_l
    }

    /// Checks that the motion from `from` (the committed kinematics) to `to` can be
    /// committed: finite, within the angle grid's range, turning by at most
    /// [`MAX_COMMIT_ROTATION`], the centre within half the bit radius. Its cost is fixed.
    #[inline]
    pub fn check_motion(&self, from: &Kinematics, to: &Kinematics) -> Result<(), CommitError> {
        let k = to;
        // One test of the usual case: a sum of finite values is finite unless it
        // overflows, and then the full test below decides.
        let sum = k.x + k.y + k.z + k.theta + k.vx + k.vy + k.vz + k.omega;
        let half = 0.5 * self.params.r;
        if sum.is_finite()
            && k.theta.abs() <= self.max_theta
            && (k.theta - from.theta).abs() <= MAX_COMMIT_ROTATION
            && (self.lateral.is_none() || k.x * k.x + k.y * k.y <= half * half)
        {
            return Ok(());
        }
        self.check_motion_full(from, to)
    }

    /// [`Self::check_motion`] of a motion whose eight values are known to be finite and
    /// whose centre is known to lie within half the bit radius (as
    /// `Model::trial` has tested, with the same arithmetic: 0.25 r r is (r / 2)^2 bit for
    /// bit): only the two angle tests are left to the usual case.
    #[inline]
    pub(crate) fn check_rotation(
        &self,
        from: &Kinematics,
        to: &Kinematics,
    ) -> Result<(), CommitError> {
        if to.theta.abs() <= self.max_theta && (to.theta - from.theta).abs() <= MAX_COMMIT_ROTATION
        {
            return Ok(());
        }
        self.check_motion_full(from, to)
    }

    /// Largest rotation angle the grid can index, rad.
    fn theta_range(&self) -> f64 {
        MAX_NODE as f64 * TAU / self.params.angular_nodes as f64
    }

    /// [`Self::check_motion`], each condition on its own, naming the first that fails.
    #[cold]
    fn check_motion_full(&self, from: &Kinematics, to: &Kinematics) -> Result<(), CommitError> {
        let k = to;
        for (name, value) in [
            ("x", k.x),
            ("y", k.y),
            ("z", k.z),
            ("theta", k.theta),
            ("vx", k.vx),
            ("vy", k.vy),
            ("vz", k.vz),
            ("omega", k.omega),
        ] {
            if !value.is_finite() {
                return Err(CommitError::NotFinite { name, value });
            }
        }
        let max = self.theta_range();
        if k.theta.abs() > max {
            return Err(CommitError::AngleOutOfRange {
                theta: k.theta,
                max,
            });
        }
        let rotation = k.theta - from.theta;
        // (finite here: both angles are)
        if rotation.abs() > MAX_COMMIT_ROTATION {
            return Err(CommitError::JumpTooLarge { rotation });
        }
        let half = 0.5 * self.params.r;
        if self.lateral.is_some() && k.x * k.x + k.y * k.y > half * half {
            return Err(CommitError::OffCentre {
                offset: k.x.hypot(k.y),
                max: half,
            });
        }
        Ok(())
    }

    /// Commits an accepted step from `from` to `to` and returns the interaction at `to`
    /// against the history just committed. `acting` is the interaction that acted during
    /// the step (the one at `from`; its lateral pull-backs are recorded). Blades that come
    /// into lateral contact at `to` are counted as contact events. A motion that
    /// [`BitRock::check_motion`] refuses records nothing and returns its error.
    pub fn commit(
        &mut self,
        from: &Kinematics,
        to: &Kinematics,
        acting: &Contact,
    ) -> Result<Contact, CommitError> {
        self.check_motion(from, to)?;
        let mut contact = *acting;
        self.commit_checked(from, to, &mut contact);
        Ok(contact)
    }

    /// [`Self::commit`] of a motion that [`Self::check_motion`] has accepted: `contact`
    /// holds the acting interaction at `from` and, on return, the interaction at `to`
    /// (evaluated in place, after the history has taken the motion).
    #[inline]
    pub(crate) fn commit_checked(
        &mut self,
        from: &Kinematics,
        to: &Kinematics,
        contact: &mut Contact,
    ) {
        self.commit_as::<false>(from, to, contact);
    }

    /// [`Self::commit_checked`] of a `contact` whose lateral contacts the record already
    /// holds: the interaction the last commit returned, or one the record was settled on
    /// ([`Self::settle_contacts`]). The contacts at `from` are then the record itself
    /// (`lateral_contacts` applied twice changes nothing), not derived again.
    #[inline]
    pub(crate) fn commit_settled(
        &mut self,
        from: &Kinematics,
        to: &Kinematics,
        contact: &mut Contact,
    ) {
        debug_assert_eq!(lateral_contacts(contact, self.in_contact), self.in_contact);
        self.commit_as::<true>(from, to, contact);
    }

    /// [`Self::commit_checked`], or [`Self::commit_settled`] if `SETTLED`.
    #[inline(always)]
    fn commit_as<const SETTLED: bool>(
        &mut self,
        from: &Kinematics,
        to: &Kinematics,
        contact: &mut Contact,
    ) {
        match &mut self.axial {
            AxialHistory::Profile(u) => {
                u.commit(from.theta, to.theta, from.z, to.z, self.params.d_ac)
            }
            AxialHistory::Delay(line) => line.commit(from.theta, to.theta, from.z, to.z),
        }
        let Some(lat) = &mut self.lateral else {
            // Without lateral cutting every lateral depth is minus infinity: no blade is
            // or comes into contact (what `lateral_contacts` gives, without its loops).
            self.evaluate_into(to, contact);
            self.in_contact = 0;
            return;
        };
        // The contacts at `from`: those already recorded there when `contact` is the
        // interaction a previous commit returned, else those it shows now.
        let before = if SETTLED {
            self.in_contact
        } else {
            lateral_contacts(contact, self.in_contact)
        };
        lat.commit(
            from.theta,
            to.theta,
            [from.x, from.y],
            [to.x, to.y],
            &contact.pull[..contact.n],
        );
        self.evaluate_into(to, contact);
        let after = lateral_contacts(contact, before);
        let entered = after & !before;
        if entered != 0 {
            // (rare: the count of bits is a dozen instructions without a popcnt)
            self.contact_events += entered.count_ones() as u64;
        }
        self.in_contact = after;
    }

    /// Records the blades in lateral contact at the interaction `c` of the current
    /// position as the starting contacts (a start before any commit).
    pub fn settle_contacts(&mut self, c: &Contact) {
        self.in_contact = lateral_contacts(c, self.in_contact);
    }

    /// Takes the contact record a snapshot before format 4 kept beside the interaction.
    pub(crate) fn adopt_record(&mut self, contact_events: u64, in_contact: u32) {
        self.contact_events = contact_events;
        self.in_contact = in_contact;
    }

    /// Lateral contact events committed so far.
    pub fn contact_events(&self) -> u64 {
        self.contact_events
    }

    /// Blades in lateral contact at the committed position (bit i for blade i).
    pub fn in_contact(&self) -> u32 {
        self.in_contact
    }

    /// Blades in lateral contact (bit mask) at the interaction `c` of a position reached
    /// from the committed one, without committing it.
    pub fn contacts_at(&self, c: &Contact) -> u32 {
        lateral_contacts(c, self.in_contact)
    }

    /// Contact events counted if the position of interaction `c` were committed next.
    pub fn events_at(&self, c: &Contact) -> u64 {
        self.contact_events + (self.contacts_at(c) & !self.in_contact).count_ones() as u64
    }

    /// The axial profile, for DBTD.
    pub fn profile(&self) -> Option<&AxialProfile> {
        match &self.axial {
            AxialHistory::Profile(u) => Some(u),
            AxialHistory::Delay(_) => None,
        }
    }

    /// The lateral history, when lateral cutting is on.
    pub fn lateral(&self) -> Option<&LateralHistory> {
        self.lateral.as_ref()
    }

    /// Bytes held by the histories.
    pub fn memory_bytes(&self) -> usize {
        let axial = match &self.axial {
            AxialHistory::Profile(u) => u.memory_bytes(),
            AxialHistory::Delay(d) => d.memory_bytes(),
        };
        axial + self.lateral.as_ref().map_or(0, |l| l.memory_bytes())
    }

    /// Checks a restored interaction against the (validated) parameters `p` of its owner
    /// before anything is derived from it: its own copy of the parameters equal to `p`,
    /// the history kinds the model and the lateral switch call for, and each history.
    pub(crate) fn check(&self, p: &Params) -> Result<(), String> {
        if !same_params(&self.params, p) {
            return Err(
                "the bit-rock interaction's copy of the parameters differs from the model's".into(),
            );
        }
        match (&self.axial, p.model) {
            (AxialHistory::Profile(u), ModelKind::Dbtd) => u.check(p)?,
            (AxialHistory::Delay(d), ModelKind::Rgd) => d.check(p)?,
            _ => {
                return Err(format!(
                    "axial history does not belong to the {:?} model",
                    p.model
                ));
            }
        }
        let n = p.n_blades;
        if n < u32::BITS && self.in_contact >> n != 0 {
            return Err(format!(
                "contact mask {:#x} names blades beyond n_blades = {n}",
                self.in_contact
            ));
        }
        let lateral = p.model == ModelKind::Dbtd && p.lateral_cutting;
        match (&self.lateral, lateral) {
            (Some(l), true) => l.check(p),
            (None, false) => Ok(()),
            _ => Err(format!(
                "lateral history is {} while lateral_cutting = {} for the {:?} model",
                if self.lateral.is_some() {
                    "present"
                } else {
                    "missing"
                },
                p.lateral_cutting as u8,
                p.model
            )),
        }
    }
}

/// Bitwise equality of two parameter sets (so that -0.0 and 0.0 differ and no NaN hides).
pub(crate) fn same_params(a: &Params, b: &Params) -> bool {
    super::params::PARAMETERS
        .iter()
        .all(|i| (i.get)(a).to_bits() == (i.get)(b).to_bits())
}

impl From<AxialProfile> for AxialHistory {
    fn from(u: AxialProfile) -> Self {
        AxialHistory::Profile(u)
    }
}

#[cfg(test)]
mod tests {
    use super::{BitRock, lateral_contacts};
    use crate::model::params::MAX_BLADES;
    use crate::model::{Model, Params, RPM};

    /// The blade directions (the 4-blade count by its own loop) are the blades' angles
    /// rotated by theta, `(cos, sin)(theta) x (cos, sin)(theta_i)` as complex numbers, for 1
    /// to 6 blades, equal and unequal, at random angles; entries beyond the blades are
    /// left as they were.
    #[test]
    fn the_blade_directions_are_the_blade_angles_rotated() {
        let unequal = [0.0, 85.0, 180.0, 275.0];
        let mut rng = crate::model::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
        for (n_blades, angles) in (1..=6).map(|n| (n, None)).chain([(4, Some(unequal))]) {
            let mut p = Params {
                angular_nodes: 720,
                n_blades,
                ..Params::default()
            };
            if let Some(a) = angles {
                p.blade_angles_deg[..4].copy_from_slice(&a);
            }
            let bit = BitRock::new(p, 0.0, 0.0);
            for _ in 0..200 {
                let theta = (rng.unit() - 0.3) * 1e3;
                let mut out = [[7.0; 2]; MAX_BLADES];
                assert_eq!(bit.directions(theta, &mut out), n_blades as usize);
                let (s, c) = crate::model::sincos::sin_cos(theta);
                for (i, o) in out.iter().enumerate() {
                    let want = if i < n_blades as usize {
                        let (si, ci) = bit.layout().angle(i).sin_cos();
                        [c * ci - s * si, s * ci + c * si]
                    } else {
                        [7.0; 2]
                    };
                    assert_eq!(o.map(f64::to_bits), want.map(f64::to_bits), "blade {i}");
                }
            }
        }
    }

    /// The model commits by [`super::BitRock::commit_settled`]: its contact record must be
    /// settled on its interaction after creation, after every step and after a restore
    /// (through a whirl with many contact events), and a restored model counts the same
    /// events as the one it was saved from.
    #[test]
    fn the_models_contact_record_stays_settled_on_its_interaction() {
        let p = Params {
            omega0: 270.0 * RPM,
            ..Params::default()
        };
        let settled = |m: &Model| {
            let record = m.bit_rock().in_contact();
            lateral_contacts(m.contact(), record) == record
        };
        let mut m = Model::new(p).unwrap();
        assert!(settled(&m));
        let mut restored = None;
        for i in 0..15_000 {
            m.step().unwrap();
            assert!(settled(&m), "step {i}");
            if i == 7_000 {
                let r = Model::load_state(&m.save_state()).unwrap();
                assert!(settled(&r));
                restored = Some(r);
            }
            if let Some(r) = &mut restored {
                if i > 7_000 {
                    r.step().unwrap();
                    assert!(settled(r), "restored, step {i}");
                    assert_eq!(r.contact_events(), m.contact_events(), "step {i}");
                    assert_eq!(r.bit_rock().in_contact(), m.bit_rock().in_contact());
                }
            }
        }
        let events = m.contact_events();
        assert!(events > 50, "only {events} contact events");
    }
}
