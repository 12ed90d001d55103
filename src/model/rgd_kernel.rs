//! The RGD step on its own: the axial-torsional bit with equally spaced blades, one
//! blade-equivalent law (the one-blade law times N) and the single delay line.
//!
//! [`super::Model`] picks this kernel once, when it is built or restored, for the RGD
//! model with equally spaced blades; every step then goes through it (a match, no other
//! dispatch). It calls the physics of the general step (the string's drive, the
//! resolution of the switching factors [`FaceLaw::resolve`], the bit-node update
//! [`bit_node::step`], the one-blade law through [`super::BitRock::commit_rgd`]) without
//! the lateral machinery that RGD does not use: no 16-wide arrays are copied, the lateral
//! state (which RGD never moves) is not checked again, and the checks of the new state
//! are one test of the usual case. When that test fails, the kernel gives the step back
//! to the general path, which computes the same values and names the error as it always
//! has; so results, errors and saved state are those of the general step bit for bit.

use super::bit_node;
use super::bitrock::MAX_COMMIT_ROTATION;
use super::contact::{FaceLaw, Loads};
use super::nodes::MAX_NODE;
use super::params::{AxialDrive, ModelKind, Params};
use super::stepper::{BitState, Inputs, runaway_stretch, string_drive};
use std::f64::consts::TAU;

/// What the RGD step needs of the parameters, derived once.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RgdKernel {
    /// The blade count as the factor of the one-blade law.
    pub(crate) n: f64,
    /// Largest magnitude of the axial stretch z - z_hook, m (beyond it: AxialRunaway).
    max_stretch: f64,
    /// Largest rotation angle the angle grid indexes, rad.
    max_theta: f64,
    /// The bit node (no lateral support).
    node: bit_node::BitNode,
    /// A guess of the delay line's node at the next step (see
    /// [`super::delay::DelayLine::delayed_z_guessed`]); it changes no value, only how
    /// soon the delayed position is known.
    pub(crate) guess: i64,
    /// Angle nodes per rad/s of angular speed over one step, dt / delta.
    nodes_per_speed: f64,
}

impl RgdKernel {
    /// The kernel for the (validated) parameters `p`, when it applies: the RGD model with
    /// equally spaced blades.
    pub(crate) fn of(p: &Params) -> Option<RgdKernel> {
        let layout = super::blades::BladeLayout::of(p);
        (p.model == ModelKind::Rgd && layout.is_equal()).then(|| RgdKernel {
            n: layout.n() as f64,
            max_stretch: runaway_stretch(p.w0, p.k_a),
            max_theta: MAX_NODE as f64 * TAU / p.angular_nodes as f64,
            node: bit_node::BitNode {
                mass: p.m,
                inertia: p.j,
                lateral: None,
            },
            guess: 0,
            nodes_per_speed: p.dt * p.angular_nodes as f64 / TAU,
        })
    }

    /// Guesses the delay line's node at the next step from the quotient `x` it was the
    /// floor of at this one and the angular speed `omega` (rad/s): the node of the
    /// quotient one step on at this speed, less a half so that the guess and the next
    /// node cover it.
    #[inline(always)]
    pub(crate) fn guess_next(&mut self, x: f64, omega: f64) {
        self.guess = super::nodes::floor_i64(x + omega * self.nodes_per_speed - 0.5);
    }

    /// The state after a whole step of `p.dt` from `s` under `inputs` after `steps` whole
    /// steps from the start, with the face law `face` of the state `s`, and the loads it
    /// applied; `None`
    /// when a check of the new state fails or cannot be decided by the quick test (the
    /// general step then decides and names the error).
    #[inline(always)]
    pub(crate) fn trial(
        &self,
        p: &Params,
        s: &BitState,
        inputs: &Inputs,
        steps: u64,
        face: &FaceLaw,
    ) -> Option<(BitState, Loads)> {
        let h = p.dt;
        // (the time of the step start, as `Model::grid_elapsed` gives it)
        let e0 = || steps as f64 * h;
        let constant = inputs.rates == [0.0; 3];
        let inputs_a = if constant {
            (inputs.omega0, inputs.v0, inputs.w0)
        } else {
            inputs.at(e0())
        };
        let (f_drive, t_drive) = string_drive(p, inputs_a, s);
        let k0 = s.kin;
        let (loads, _, _) = face.resolve(k0.omega, k0.vz, f_drive, t_drive);
        let k1 = bit_node::step(
            &k0,
            &self.node,
            &bit_node::NodeLoads::from_loads(&loads, f_drive, t_drive),
            h,
        );
        let (om_a, v_a, _) = inputs_a;
        let (om_b, v_b, _) = if constant {
            inputs_a
        } else {
            inputs.at(e0() + h)
        };
        let phi = s.phi + 0.5 * h * (om_a + om_b);
        let z_hook = match p.axial_drive {
            AxialDrive::Rop => s.z_hook + 0.5 * h * (v_a + v_b),
            AxialDrive::Wob => s.z_hook + (k1.z - k0.z),
        };
        // The lateral state is the finite one of `s`, unmoved: the six values that moved
        // are finite if their sum is; the lateral runaway cannot fire (the centre is where
        // every earlier step, or the check of a restored state, accepted it).
        let sum = k1.z + k1.theta + k1.vz + k1.omega + phi + z_hook;
        let stretch = k1.z - z_hook;
        if sum.is_finite()
            && stretch.abs() <= self.max_stretch
            && k1.theta.abs() <= self.max_theta
            && (k1.theta - k0.theta).abs() <= MAX_COMMIT_ROTATION
        {
            Some((
                BitState {
                    kin: k1,
                    phi,
                    z_hook,
                },
                loads,
            ))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::model::{Model, ModelKind, Params, RPM};

    fn rgd(rpm: f64) -> Params {
        Params {
            model: ModelKind::Rgd,
            omega0: rpm * RPM,
            ..Params::default()
        }
    }

    /// Steps `steps` times, the inputs set by `drive` before each step (by step index),
    /// the kernel's model and the general step's side by side; everything a caller sees
    /// must be the same bit for bit, errors included (the message too). Returns the
    /// number of steps taken before an error.
    fn same_as_general(p: Params, steps: u64, drive: impl Fn(u64, &mut Model)) -> u64 {
        let mut fast = Model::new(p).unwrap();
        assert!(fast.uses_kernel(), "the kernel applies to {p:?}");
        let mut slow = fast.clone().without_kernel();
        for i in 0..steps {
            drive(i, &mut fast);
            drive(i, &mut slow);
            let (a, b) = (fast.step(), slow.step());
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "step {i}");
            assert_eq!(
                format!("{:?}", fast.outputs()),
                format!("{:?}", slow.outputs()),
                "step {i}"
            );
            assert_eq!(
                format!("{:?} {:?}", fast.applied_loads(), fast.contact()),
                format!("{:?} {:?}", slow.applied_loads(), slow.contact()),
                "step {i}"
            );
            if let Err(e) = a {
                assert_eq!(fast.save_state(), slow.save_state());
                assert_eq!(e.to_string(), b.unwrap_err().to_string());
                return i;
            }
        }
        assert_eq!(fast.save_state(), slow.save_state());
        steps
    }

    #[test]
    fn the_kernel_steps_as_the_general_step_does() {
        for rpm in [40.0, 120.0] {
            assert_eq!(same_as_general(rgd(rpm), 3000, |_, _| {}), 3000);
        }
        // Imposed WOB, a steady start off, ramped inputs (the rates path).
        let p = Params {
            axial_drive: crate::model::AxialDrive::Wob,
            start: crate::model::StartMode::Rest,
            ..rgd(60.0)
        };
        assert_eq!(same_as_general(p, 3000, |_, _| {}), 3000);
        let ramp = |i: u64, m: &mut Model| {
            if i == 500 {
                let (om, v0, w0) = (m.inputs().omega0, m.inputs().v0, m.inputs().w0);
                m.set_inputs_with_rates(om, v0, w0, [-20.0, 1e-3, 5e3])
                    .unwrap();
            }
        };
        assert_eq!(same_as_general(rgd(120.0), 3000, ramp), 3000);
    }

    #[test]
    fn the_kernel_fails_as_the_general_step_does() {
        // (inputs from step 10 on, the error the general step names)
        let cases: [((f64, f64, f64), &str); 5] = [
            // A huge weight: the bit bounce grows without bound.
            ((120.0 * RPM, 0.005, 1e11), "axial spring is stretched"),
            // A top drive far too fast: the rotation of one step is refused.
            ((1e7, 0.005, 1e5), "too large to commit"),
            // Faster still: the angle leaves the range the history indexes.
            ((1e306, 0.005, 1e5), "the history can index"),
            // Beyond what doubles hold: a state variable overflows.
            ((1.7e308, 0.005, 1e5), "made theta non-finite"),
            ((120.0 * RPM, 1e306, 1e5), "made z non-finite"),
        ];
        for ((om, v0, w0), what) in cases {
            let mut fail = None;
            let mut fast = Model::new(rgd(120.0)).unwrap();
            for i in 0..1000u64 {
                if i == 10 {
                    fast.set_inputs(om, v0, w0).unwrap();
                }
                if let Err(e) = fast.step() {
                    fail = Some((i, e.to_string()));
                    break;
                }
            }
            let (at, msg) = fail.expect("the case fails");
            assert!(msg.contains(what), "{msg}");
            let drive = |i: u64, m: &mut Model| {
                if i == 10 {
                    m.set_inputs(om, v0, w0).unwrap();
                }
            };
            assert_eq!(same_as_general(rgd(120.0), 1000, drive), at, "{msg}");
        }
    }

    #[test]
    fn the_kernel_is_chosen_for_rgd_with_equal_blades_only() {
        assert!(Model::new(rgd(120.0)).unwrap().uses_kernel());
        let mut angles = rgd(120.0);
        angles.blade_angles_deg[..4].copy_from_slice(&[0.0, 85.0, 180.0, 275.0]);
        assert!(!Model::new(angles).unwrap().uses_kernel());
        assert!(!Model::new(Params::default()).unwrap().uses_kernel());
        // Restored, it is chosen again.
        let m = Model::new(rgd(40.0)).unwrap();
        assert!(Model::load_state(&m.save_state()).unwrap().uses_kernel());
    }
}
