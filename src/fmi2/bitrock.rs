//! BitRock.fmu: the bit-rock interaction alone ([`BitRock`]) behind the seam
//! ([`FmuModel`]), with its variable table: the bit's kinematics and the string's drive as
//! inputs, the rock, bit and history parameters, and the loads, depths, stick flags and
//! contact counts as outputs, each read by its getter in [`outputs`]. A step commits the
//! motion from the last committed kinematics to the current inputs by
//! [`BitRock::commit`], the stepping rule the model and the C handle use too. The coupling
//! contract is in docs/fmu.md.

use super::instance::Outcome;
use super::seam::{
    Capabilities, Constructor, FmuKind, FmuModel, StepFailure, StepNotes, refuse, stick_note,
};
use super::variables::{
    OutputTable, RPM_UNIT, ScalarType, Variable, core_parameter, core_parameters, input,
    input_starts, set_core_parameters,
};
use crate::model::bitrock::same_params;
use crate::model::num::Num;
use crate::model::persist::decode_payload;
use crate::model::{BitRock, Contact, Kinematics, Loads, Params, steady_drilling};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// Input numbers.
pub mod bitrock_in {
    /// x, y, z, theta, vx, vy, vz, omega: inputs 0..8.
    pub const KIN: usize = 0;
    /// Applied axial force of the string on the bit (down), N.
    pub const F_DRIVE: usize = 8;
    /// Applied torque of the string on the bit, N m.
    pub const T_DRIVE: usize = 9;
    /// Number of inputs.
    pub const COUNT: usize = 10;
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

/// What the outputs are read from: the interaction at the current inputs, the loads it
/// resolves against the drive, and the contact counts.
pub struct View {
    /// The interaction at the current inputs.
    pub contact: Contact,
    /// Loads resolved against `F_drive`, `T_drive`.
    pub loads: Loads,
    /// Contact events committed so far.
    pub events: u64,
    /// Blades in lateral contact at the current inputs.
    pub blades: u32,
}

/// The outputs, each with its getter.
pub fn outputs() -> &'static OutputTable<View> {
    static T: OnceLock<OutputTable<View>> = OnceLock::new();
    T.get_or_init(|| {
        use ScalarType::*;
        use bitrock_in::*;
        let all: Vec<usize> = (0..=T_DRIVE).collect();
        let axial = [KIN + 2, KIN + 3];
        let lateral = [KIN, KIN + 1, KIN + 3];
        let mut o = OutputTable::<View>::new();
        o.add(
            "Fx",
            Real,
            "N",
            "lateral force of the bit on the rock along x",
            &all,
            |v| v.loads.fx,
        );
        o.add(
            "Fy",
            Real,
            "N",
            "lateral force of the bit on the rock along y",
            &all,
            |v| v.loads.fy,
        );
        o.add(
            "Fz",
            Real,
            "N",
            "axial force of the bit on the rock (weight on bit)",
            &all,
            |v| v.loads.fz,
        );
        o.add(
            "TOB",
            Real,
            "N.m",
            "torque of the rock on the bit, T_b",
            &all,
            |v| v.loads.tb,
        );
        o.depths(&axial, &lateral, |v| {
            (v.contact.n, &v.contact.d_a, &v.contact.d_l)
        });
        o.add(
            "held_rotation",
            Boolean,
            "1",
            "rotation held stuck: omega = 0 and T_drive within the static range",
            &all,
            |v| v.loads.held_rotation as u8 as f64,
        );
        o.add(
            "held_axial",
            Boolean,
            "1",
            "axial motion held: vz = 0 and F_drive within the static range",
            &all,
            |v| v.loads.held_axial as u8 as f64,
        );
        o.add(
            "T_static_min",
            Real,
            "N.m",
            "lower end of the static torque range at zero speed",
            &all,
            |v| v.loads.torque_range[0],
        );
        o.add(
            "T_static_max",
            Real,
            "N.m",
            "upper end of the static torque range at zero speed",
            &all,
            |v| v.loads.torque_range[1],
        );
        o.add(
            "F_static_min",
            Real,
            "N",
            "lower end of the static axial force range at zero axial speed",
            &all,
            |v| v.loads.force_range[0],
        );
        o.add(
            "F_static_max",
            Real,
            "N",
            "upper end of the static axial force range at zero axial speed",
            &all,
            |v| v.loads.force_range[1],
        );
        o.add(
            "contact_events",
            Integer,
            "1",
            "lateral contact events committed so far",
            &[],
            |v| v.events.min(i32::MAX as u64) as f64,
        );
        o.add(
            "blades_in_contact",
            Integer,
            "1",
            "blades in lateral contact at the current inputs",
            &lateral,
            |v| v.blades as f64,
        );
        o
    })
}

/// The variable table of BitRock.fmu.
pub fn variables() -> Vec<Variable> {
    use bitrock_in::*;
    let d = Params::default();
    let real = ScalarType::Real;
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
            input(KIN + i, n, real, *s, u, display, desc)
        })
        .collect();
    vars.push(input(
        F_DRIVE,
        "F_drive",
        real,
        fz,
        "N",
        Some("kN"),
        "axial force the string applies to the bit (down)",
    ));
    vars.push(input(
        T_DRIVE,
        "T_drive",
        real,
        tb,
        "N.m",
        None,
        "torque the string applies to the bit",
    ));
    vars.extend(core_parameters(|n| !STRING_PARAMS.contains(&n)));
    vars.extend(outputs().variables());
    vars
}

fn kin_from(v: &[f64]) -> Kinematics {
    Kinematics {
        x: v[0],
        y: v[1],
        z: v[2],
        theta: v[3],
        vx: v[4],
        vy: v[5],
        vz: v[6],
        omega: v[7],
    }
}

/// The model behind BitRock.fmu.
#[derive(Clone, Debug)]
pub struct BitRockSim {
    /// Parameters.
    params: Params,
    /// The interaction, its history and contact record, from fmi2ExitInitializationMode on.
    bit: Option<BitRock>,
    /// Current inputs: kinematics, F_drive, T_drive.
    inputs: [f64; bitrock_in::COUNT],
    /// Kinematics up to which the history is committed.
    anchor: Kinematics,
    /// The interaction at the anchor (acts during the next committed motion); derived.
    anchor_contact: Contact,
    /// Interaction built from the current parameters for initialization mode.
    provisional: Option<BitRock>,
}

/// Serialized form: the wrapper's values and the core's own versioned, checksummed
/// snapshot of the interaction (its contact record included).
#[derive(Serialize, Deserialize)]
struct Saved {
    params: Params,
    inputs: Vec<f64>,
    anchor: Kinematics,
    core: Option<Vec<u8>>,
}

impl BitRockSim {
    fn new() -> BitRockSim {
        let inputs = input_starts(FmuKind::BitRock.variables());
        BitRockSim {
            params: Params::default(),
            bit: None,
            inputs,
            anchor: kin_from(&inputs),
            anchor_contact: Contact::default(),
            provisional: None,
        }
    }

    fn build_bit(&self) -> Outcome<BitRock> {
        self.params.validate().map_err(refuse)?;
        if let Some(msg) = crate::model::bitrock::standalone_refusal(&self.params) {
            return Err(refuse(msg));
        }
        Ok(BitRock::new(
            self.params,
            self.inputs[bitrock_in::KIN + 3],
            self.inputs[bitrock_in::KIN + 2],
        ))
    }

    /// The loads the drive inputs meet at the interaction `c` of kinematics `k`.
    fn resolve(&self, c: &Contact, k: &Kinematics) -> Loads {
        use bitrock_in::*;
        c.resolve(k.omega, k.vz, self.inputs[F_DRIVE], self.inputs[T_DRIVE])
    }

    fn restore(bytes: &[u8]) -> Result<Box<dyn FmuModel>, String> {
        let s: Saved = decode_payload(bytes).map_err(|e| e.to_string())?;
        s.params.validate().map_err(|e| e.to_string())?;
        let inputs: [f64; bitrock_in::COUNT] = s
            .inputs
            .as_slice()
            .try_into()
            .map_err(|_| "wrong number of inputs in state".to_string())?;
        if !inputs.iter().all(|x| x.is_finite()) {
            return Err("non-finite input in state".into());
        }
        let a = &s.anchor;
        let anchor = [a.x, a.y, a.z, a.theta, a.vx, a.vy, a.vz, a.omega];
        if anchor.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "FMU state: the committed kinematics {anchor:?} are not finite"
            ));
        }
        let bit = match s.core {
            Some(bytes) => Some(BitRock::load_state(&bytes).map_err(|e| e.to_string())?),
            None => None,
        };
        if bit
            .as_ref()
            .is_some_and(|b| !same_params(b.params(), &s.params))
        {
            return Err("FMU state: the model's parameters differ from the instance's".into());
        }
        let anchor_contact = bit
            .as_ref()
            .map(|b| b.evaluate(&s.anchor))
            .unwrap_or_default();
        Ok(Box::new(BitRockSim {
            params: s.params,
            bit,
            inputs,
            anchor: s.anchor,
            anchor_contact,
            provisional: None,
        }))
    }
}

impl FmuModel for BitRockSim {
    fn kind(&self) -> FmuKind {
        FmuKind::BitRock
    }

    fn boxed_clone(&self) -> Box<dyn FmuModel> {
        Box::new(self.clone())
    }

    fn input(&self, i: usize) -> f64 {
        self.inputs[i]
    }

    fn set_inputs(&mut self, values: &[(usize, f64)]) -> Outcome<()> {
        for &(i, x) in values {
            self.inputs[i] = x;
        }
        if self.bit.is_none() {
            self.anchor = kin_from(&self.inputs);
            self.provisional = None;
        }
        Ok(())
    }

    fn parameter(&self, i: usize) -> f64 {
        core_parameter(&self.params, i)
    }

    fn set_parameters(&mut self, values: &[(usize, f64)]) -> Outcome<()> {
        set_core_parameters(&mut self.params, values)?;
        self.provisional = None;
        Ok(())
    }

    fn initialize(&mut self, _start_time: f64) -> Outcome<()> {
        let mut bit = match self.provisional.take() {
            Some(b) => b,
            None => self.build_bit()?,
        };
        self.anchor = kin_from(&self.inputs);
        self.anchor_contact = bit.evaluate(&self.anchor);
        bit.settle_contacts(&self.anchor_contact);
        self.bit = Some(bit);
        Ok(())
    }

    fn initialized(&self) -> bool {
        self.bit.is_some()
    }

    fn outputs(&mut self) -> Outcome<Vec<f64>> {
        if self.bit.is_none() && self.provisional.is_none() {
            self.provisional = Some(self.build_bit()?);
        }
        let bit = self
            .bit
            .as_ref()
            .or(self.provisional.as_ref())
            .expect("an interaction was just ensured");
        let kin = kin_from(&self.inputs);
        let contact = if self.bit.is_some() && kin == self.anchor {
            self.anchor_contact
        } else {
            bit.evaluate(&kin)
        };
        let view = View {
            loads: self.resolve(&contact, &kin),
            events: bit.contact_events(),
            blades: bit.contacts_at(&contact).count_ones(),
            contact,
        };
        Ok(outputs().values(&view))
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<StepNotes, StepFailure> {
        let end = t + h;
        let held = |s: &Self, c: &Contact, k: &Kinematics| {
            let l = s.resolve(c, k);
            [l.held_rotation, l.held_axial]
        };
        let held_before = held(self, &self.anchor_contact, &self.anchor);
        let to = kin_from(&self.inputs);
        let bit = self.bit.as_mut().expect("initialized in step complete");
        let events_before = bit.contact_events();
        // A refused motion records nothing: the instance stays usable at t.
        self.anchor_contact = bit
            .commit(&self.anchor, &to, &self.anchor_contact)
            .map_err(|e| {
                StepFailure::Refused(format!(
                    "the motion from t = {t} s to {end} s cannot be committed: {e}"
                ))
            })?;
        self.anchor = to;
        let (new_events, total) = (bit.contact_events() - events_before, bit.contact_events());
        let held_after = held(self, &self.anchor_contact, &to);
        Ok(StepNotes {
            stick: stick_note(end, held_before, held_after, "held"),
            contact: (new_events > 0).then(|| {
                format!(
                    "t = {} s: {new_events} lateral contact event(s), {total} in all",
                    Num(end)
                )
            }),
        })
    }

    fn save(&self) -> Vec<u8> {
        let saved = Saved {
            params: self.params,
            inputs: self.inputs.to_vec(),
            anchor: self.anchor,
            core: self.bit.as_ref().map(|b| b.save_state()),
        };
        postcard::to_stdvec(&saved).expect("BitRock state always serializes")
    }
}

/// BitRock.fmu's row in the seam's table.
pub const CONSTRUCTOR: Constructor = Constructor {
    kind: FmuKind::BitRock,
    model_identifier: "BitRock",
    summary: "Bit-rock interaction with its cutting history, for an external drill-string model",
    tag: 2,
    variables,
    new: || Box::new(BitRockSim::new()),
    restore: BitRockSim::restore,
    capabilities: Capabilities {
        can_interpolate_inputs: false,
        default_stop_time: 1.0,
        default_step: 0.001,
    },
};
