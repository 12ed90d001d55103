//! The three faces that step the bit-rock interaction count the same lateral contact events
//! for the same motion: the whole model (`Model`, as DBTD.fmu and `dbtd_model` do),
//! BitRock.fmu fed the model's kinematics step by step, and the C bit-rock handle
//! committing the same steps (`dbtd_bitrock_commit`, read by `dbtd_bitrock_contacts`).
//! All three go through `BitRock::commit`; before it, BitRock.fmu kept its own copy of the
//! rule and the C handle counted nothing.
//!
//! Needs the built library: `cargo build --release --lib`.

mod fmi_host;

use dbtd::capi::bitrock::{
    dbtd_bitrock, dbtd_bitrock_commit, dbtd_bitrock_contacts, dbtd_bitrock_create,
    dbtd_bitrock_free, dbtd_bitrock_restore_state, dbtd_bitrock_save_state,
    dbtd_bitrock_state_size, dbtd_kinematics,
};
use dbtd::capi::dbtd_status;
use dbtd::capi::params::{dbtd_params, dbtd_params_default};
use dbtd::fmi2::FmuKind;
use dbtd::model::{Kinematics, Model, Params};
use fmi_host::*;

const KIN: [&str; 8] = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega"];

fn values(k: &Kinematics) -> [f64; 8] {
    [k.x, k.y, k.z, k.theta, k.vx, k.vy, k.vz, k.omega]
}

fn c_kin(k: &Kinematics) -> dbtd_kinematics {
    let [x, y, z, theta, vx, vy, vz, omega] = values(k);
    let struct_size = std::mem::size_of::<dbtd_kinematics>();
    dbtd_kinematics {
        struct_size,
        x,
        y,
        z,
        theta,
        vx,
        vy,
        vz,
        omega,
    }
}

/// (events, blades in contact) of a C handle.
fn c_contacts(h: *const dbtd_bitrock) -> (u64, u32) {
    let (mut events, mut blades) = (u64::MAX, u32::MAX);
    // SAFETY: a live handle and writable outputs.
    let s = unsafe { dbtd_bitrock_contacts(h, &mut events, &mut blades) };
    assert_eq!(s, dbtd_status::Ok);
    (events, blades)
}

/// (contact_events, blades_in_contact) of a BitRock.fmu instance.
fn fmu_contacts(f: &Fmu) -> (u64, u32) {
    let vrs = [
        vr(FmuKind::BitRock, "contact_events"),
        vr(FmuKind::BitRock, "blades_in_contact"),
    ];
    let mut out = [-1i32; 2];
    // SAFETY: arrays of the given length on a live instance.
    let s = unsafe { (f.api.get_integer)(f.c, vrs.as_ptr(), 2, out.as_mut_ptr()) };
    assert_eq!(s, OK);
    (out[0] as u64, out[1] as u32)
}

/// A copy of a C handle through its saved state (the contact record included).
fn c_round_trip(h: *mut dbtd_bitrock, p: &dbtd_params, k: &Kinematics) -> *mut dbtd_bitrock {
    let mut size = 0;
    let mut copy: *mut dbtd_bitrock = std::ptr::null_mut();
    // SAFETY: live handles, buffers of the sizes given.
    unsafe {
        assert_eq!(dbtd_bitrock_state_size(h, &mut size), dbtd_status::Ok);
        let mut buf = vec![0u8; size];
        assert_eq!(
            dbtd_bitrock_save_state(h, buf.as_mut_ptr(), size, &mut size),
            dbtd_status::Ok
        );
        // A fresh handle elsewhere, then replaced by the saved state.
        assert_eq!(
            dbtd_bitrock_create(p, k.theta + 1.0, 0.0, &mut copy),
            dbtd_status::Ok
        );
        assert_eq!(
            dbtd_bitrock_restore_state(copy, buf.as_ptr(), size),
            dbtd_status::Ok
        );
        dbtd_bitrock_free(h);
    }
    copy
}

#[test]
fn model_bitrock_fmu_and_c_handle_count_the_same_contact_events() {
    let params = Params::default();
    let mut model = Model::new(params).unwrap();
    let dt = params.dt;
    let k0 = model.state().kin;

    let api = Api::load();
    let fmu = Fmu::new(&api, FmuKind::BitRock);
    assert_eq!(
        fmu.start(0.0, |f| assert_eq!(f.set(&KIN, &values(&k0)), OK)),
        OK
    );

    // SAFETY: zeroed is a valid dbtd_params (numbers only).
    let mut p: dbtd_params = unsafe { std::mem::zeroed() };
    p.struct_size = std::mem::size_of::<dbtd_params>();
    let mut h: *mut dbtd_bitrock = std::ptr::null_mut();
    // SAFETY: writable structs and out-pointers.
    unsafe {
        assert_eq!(dbtd_params_default(&mut p), dbtd_status::Ok);
        assert_eq!(
            dbtd_bitrock_create(&p, k0.theta, k0.z, &mut h),
            dbtd_status::Ok
        );
    }

    let steps = (3.0 / dt).round() as usize;
    let mut prev = k0;
    let mut checked = 0;
    for i in 1..=steps {
        model.step().unwrap();
        let k = model.state().kin;
        assert_eq!(fmu.set(&KIN, &values(&k)), OK);
        assert_eq!(fmu.step((i - 1) as f64 * dt, dt), OK, "step {i}");
        // SAFETY: a live handle and readable kinematics.
        let s = unsafe { dbtd_bitrock_commit(h, &c_kin(&prev), &c_kin(&k)) };
        assert_eq!(s, dbtd_status::Ok, "step {i}");
        prev = k;
        if i % 50 == 0 || i == steps {
            let o = model.outputs();
            let want = (o.contact_events, o.blades_in_contact);
            assert_eq!(fmu_contacts(&fmu), want, "BitRock.fmu at step {i}");
            assert_eq!(c_contacts(h), want, "C handle at step {i}");
            checked += 1;
        }
        if i == steps / 2 {
            h = c_round_trip(h, &p, &k);
        }
    }
    let events = model.outputs().contact_events;
    assert!(
        events >= 20,
        "the run must have contact events to compare: {events}"
    );
    assert!(checked > 100);
    // SAFETY: owned here.
    unsafe { dbtd_bitrock_free(h) };
}
