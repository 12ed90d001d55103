//! DBTD.fmu: the whole model ([`Model`]) behind the seam ([`FmuModel`]), with its variable
//! table: the inputs `omega0 v0 w0`, every core parameter but those three, and the outputs,
//! each read from the model's [`Outputs`] by its getter in [`outputs`].

use super::instance::Outcome;
use super::seam::{
    Capabilities, Constructor, FmuKind, FmuModel, StepFailure, StepNotes, refuse, stick_note,
};
use super::variables::{
    OutputTable, RPM_UNIT, ScalarType, Variable, core_parameter, core_parameters,
    set_core_parameters, top_drive_inputs,
};
use crate::model::bitrock::same_params;
use crate::model::persist::decode_payload;
use crate::model::{Model, Outputs, Params};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// Input numbers.
pub mod dbtd_in {
    /// Top-drive speed, rad/s.
    pub const OMEGA0: usize = 0;
    /// Hook speed, m/s.
    pub const V0: usize = 1;
    /// Weight on bit W0, N.
    pub const W0: usize = 2;
}

// `top_drive_inputs` declares these three at value references 0, 1, 2.
const _: () = assert!(dbtd_in::OMEGA0 == 0 && dbtd_in::V0 == 1 && dbtd_in::W0 == 2);

/// The parameters that DBTD.fmu carries as inputs instead.
pub const DBTD_INPUT_PARAMS: [&str; 3] = ["omega0", "v0", "w0"];

/// What the outputs are read from: the model's outputs and its blade count.
pub struct View {
    /// The model's outputs.
    pub o: Outputs,
    /// Blades of the model.
    pub n_blades: usize,
}

/// A kinematic output: name, unit, description, getter.
type KinRow = (&'static str, &'static str, &'static str, fn(&View) -> f64);

/// The outputs, each with its getter.
pub fn outputs() -> &'static OutputTable<View> {
    static T: OnceLock<OutputTable<View>> = OnceLock::new();
    T.get_or_init(|| {
        use ScalarType::*;
        use dbtd_in::*;
        let mut o = OutputTable::<View>::new();
        let kin: [KinRow; 8] = [
            (
                "x",
                "m",
                "lateral position of the bit centre along x",
                |v| v.o.kin.x,
            ),
            (
                "y",
                "m",
                "lateral position of the bit centre along y",
                |v| v.o.kin.y,
            ),
            ("z", "m", "axial position of the bit (down)", |v| v.o.kin.z),
            (
                "theta",
                "rad",
                "rotation angle of the bit (unwrapped)",
                |v| v.o.kin.theta,
            ),
            (
                "vx",
                "m/s",
                "lateral velocity of the bit centre along x",
                |v| v.o.kin.vx,
            ),
            (
                "vy",
                "m/s",
                "lateral velocity of the bit centre along y",
                |v| v.o.kin.vy,
            ),
            (
                "vz",
                "m/s",
                "axial velocity of the bit (rate of penetration)",
                |v| v.o.kin.vz,
            ),
            ("omega", "rad/s", "angular velocity of the bit", |v| {
                v.o.kin.omega
            }),
        ];
        for (name, unit, desc, get) in kin {
            o.add(name, Real, unit, desc, &[], get);
        }
        o.add(
            "rpm",
            Real,
            RPM_UNIT,
            "bit speed in revolutions per minute (omega)",
            &[],
            |v| v.o.rpm,
        );
        let all = [OMEGA0, V0, W0];
        o.add(
            "Fx",
            Real,
            "N",
            "lateral force of the bit on the rock along x",
            &all,
            |v| v.o.fx,
        );
        o.add(
            "Fy",
            Real,
            "N",
            "lateral force of the bit on the rock along y",
            &all,
            |v| v.o.fy,
        );
        o.add(
            "WOB",
            Real,
            "N",
            "weight on bit taken by the rock, F_z",
            &[V0, W0],
            |v| v.o.wob,
        );
        o.add(
            "TOB",
            Real,
            "N.m",
            "torque of the rock on the bit, T_b",
            &all,
            |v| v.o.tob,
        );
        o.add(
            "top_torque",
            Real,
            "N.m",
            "torque of the string at the top drive",
            &[OMEGA0],
            |v| v.o.top_torque,
        );
        o.add(
            "string_force",
            Real,
            "N",
            "axial force of the string's spring and damper on the bit",
            &[V0],
            |v| v.o.string_force,
        );
        o.depths(&[], &[], |v| (v.n_blades, &v.o.d_a, &v.o.d_l));
        o.add(
            "stuck",
            Boolean,
            "1",
            "the rotation of the bit is stuck (omega = 0)",
            &[],
            |v| v.o.stuck as u8 as f64,
        );
        o.add(
            "stuck_axial",
            Boolean,
            "1",
            "the axial motion of the bit is stuck (vz = 0)",
            &[],
            |v| v.o.stuck_axial as u8 as f64,
        );
        o.add(
            "contact_events",
            Integer,
            "1",
            "lateral contact events so far (saturates at 2^31-1)",
            &[],
            |v| v.o.contact_events.min(i32::MAX as u64) as f64,
        );
        o.add(
            "blades_in_contact",
            Integer,
            "1",
            "blades in lateral contact now",
            &[],
            |v| v.o.blades_in_contact as f64,
        );
        // Appended after the outputs of earlier versions, so theirs keep their references.
        o.add(
            "stuck_lateral",
            Boolean,
            "1",
            "the lateral motion of the bit is stuck at a rigid wall (option lateral_stick)",
            &[],
            |v| v.o.stuck_lateral as u8 as f64,
        );
        o
    })
}

/// The variable table of DBTD.fmu.
pub fn variables() -> Vec<Variable> {
    let mut vars = Vec::from(top_drive_inputs(
        "hook speed (down), imposed when axial_drive = 0; not used when axial_drive = 1",
        "weight W0: the string's static weight at the start when axial_drive = 0 (imposed ROP), the weight held on the bit when axial_drive = 1 (imposed WOB)",
    ));
    vars.extend(core_parameters(|n| !DBTD_INPUT_PARAMS.contains(&n)));
    vars.extend(outputs().variables());
    vars
}

/// The model behind DBTD.fmu.
#[derive(Clone, Debug)]
pub struct DbtdSim {
    /// Parameters (the inputs' initial values go into omega0, v0, w0).
    params: Params,
    /// The model, from fmi2ExitInitializationMode on.
    model: Option<Model>,
    /// Input rates set by fmi2SetRealInputDerivatives (order 1), per second.
    rates: [f64; 3],
    /// Model built from the current parameters for the outputs of initialization mode.
    provisional: Option<Model>,
}

/// Serialized form: the wrapper's values and the core's own versioned, checksummed
/// snapshot of the model.
#[derive(Serialize, Deserialize)]
struct Saved {
    params: Params,
    rates: [f64; 3],
    core: Option<Vec<u8>>,
}

impl DbtdSim {
    fn new() -> DbtdSim {
        DbtdSim {
            params: Params::default(),
            model: None,
            rates: [0.0; 3],
            provisional: None,
        }
    }

    fn restore(bytes: &[u8]) -> Result<Box<dyn FmuModel>, String> {
        let s: Saved = decode_payload(bytes).map_err(|e| e.to_string())?;
        s.params.validate().map_err(|e| e.to_string())?;
        if !s.rates.iter().all(|x| x.is_finite()) {
            return Err("non-finite input in state".into());
        }
        let model = match s.core {
            Some(bytes) => Some(Model::load_state(&bytes).map_err(|e| e.to_string())?),
            None => None,
        };
        if model
            .as_ref()
            .is_some_and(|m| !same_params(m.params(), &s.params))
        {
            return Err("FMU state: the model's parameters differ from the instance's".into());
        }
        Ok(Box::new(DbtdSim {
            params: s.params,
            model,
            rates: s.rates,
            provisional: None,
        }))
    }
}

impl FmuModel for DbtdSim {
    fn kind(&self) -> FmuKind {
        FmuKind::Dbtd
    }

    fn boxed_clone(&self) -> Box<dyn FmuModel> {
        Box::new(self.clone())
    }

    fn input(&self, i: usize) -> f64 {
        match &self.model {
            Some(m) => {
                let (o, v, w) = m.inputs().at(m.time());
                [o, v, w][i]
            }
            None => [self.params.omega0, self.params.v0, self.params.w0][i],
        }
    }

    fn set_inputs(&mut self, values: &[(usize, f64)]) -> Outcome<()> {
        match &mut self.model {
            Some(m) => {
                let (o, v, w) = m.inputs().at(m.time());
                let mut u = [o, v, w];
                for &(i, x) in values {
                    u[i] = x;
                    // A new value starts a new polynomial: its rate is cleared.
                    self.rates[i] = 0.0;
                }
                m.set_inputs_with_rates(u[0], u[1], u[2], self.rates)
                    .map_err(refuse)
            }
            None => {
                self.provisional = None;
                for &(i, x) in values {
                    self.rates[i] = 0.0;
                    match i {
                        dbtd_in::OMEGA0 => self.params.omega0 = x,
                        dbtd_in::V0 => self.params.v0 = x,
                        _ => self.params.w0 = x,
                    }
                }
                Ok(())
            }
        }
    }

    fn set_input_rates(&mut self, values: &[(usize, f64)]) -> Outcome<()> {
        for &(i, x) in values {
            self.rates[i] = x;
        }
        if let Some(m) = &mut self.model {
            let (o, v, w) = m.inputs().at(m.time());
            m.set_inputs_with_rates(o, v, w, self.rates)
                .map_err(refuse)?;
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

    fn initialize(&mut self, start_time: f64) -> Outcome<()> {
        let mut m = match self.provisional.take() {
            Some(m) => m,
            None => Model::new(self.params).map_err(refuse)?,
        };
        m.set_start_time(start_time).map_err(refuse)?;
        let p = &self.params;
        m.set_inputs_with_rates(p.omega0, p.v0, p.w0, self.rates)
            .map_err(refuse)?;
        self.model = Some(m);
        Ok(())
    }

    fn initialized(&self) -> bool {
        self.model.is_some()
    }

    fn outputs(&mut self) -> Outcome<Vec<f64>> {
        if self.model.is_none() && self.provisional.is_none() {
            self.provisional = Some(Model::new(self.params).map_err(refuse)?);
        }
        let m = self
            .model
            .as_ref()
            .or(self.provisional.as_ref())
            .expect("a model was just ensured");
        Ok(outputs().values(&View {
            o: m.outputs(),
            n_blades: m.params().n_blades as usize,
        }))
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<StepNotes, StepFailure> {
        let end = t + h;
        let m = self.model.as_mut().expect("initialized in step complete");
        let before = m.outputs();
        // The model counts its own time from the start time (whole steps and a lead):
        // the target is one step on from there, whatever the rounding of the importer's
        // clock (checked against the tolerance by the instance).
        let target = m.elapsed() + h;
        if let Err(e) = m.advance_to_elapsed(target) {
            return Err(StepFailure::Failed {
                time: m.time(),
                message: e.to_string(),
            });
        }
        let after = m.outputs();
        let events = after.contact_events - before.contact_events;
        Ok(StepNotes {
            stick: stick_note(
                end,
                [before.stuck, before.stuck_axial],
                [after.stuck, after.stuck_axial],
                "stuck",
            ),
            contact: (events > 0).then(|| {
                format!(
                    "t = {end} s: {events} lateral contact event(s), {} blade(s) in contact, {} in all",
                    after.blades_in_contact, after.contact_events
                )
            }),
        })
    }

    fn save(&self) -> Vec<u8> {
        let saved = Saved {
            params: self.params,
            rates: self.rates,
            core: self.model.as_ref().map(|m| m.save_state()),
        };
        postcard::to_stdvec(&saved).expect("DBTD state always serializes")
    }
}

/// DBTD.fmu's row in the seam's table.
pub const CONSTRUCTOR: Constructor = Constructor {
    kind: FmuKind::Dbtd,
    model_identifier: "DBTD",
    summary: "Drill-bit time-delay model: lumped drill string with bit-rock interaction and history",
    tag: 1,
    variables,
    new: || Box::new(DbtdSim::new()),
    restore: DbtdSim::restore,
    capabilities: Capabilities {
        can_interpolate_inputs: true,
        default_stop_time: 10.0,
        default_step: 0.001,
    },
};
