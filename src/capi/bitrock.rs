//! The bit-rock interaction alone, for rigs that own their drill string: the loads at
//! given bit kinematics, and the commit of an accepted step into the cutting history.

use super::boundary::{
    Failure, SizedStruct, finite, guard, read_sized, try_mut, try_out, try_ref, try_slice_mut,
    write_sized,
};
use super::dbtd_status;
use super::handle::{self, Handle, clear, give, opaque};
use super::model::write_depths;
use super::params::dbtd_params;
use crate::model::{BitRock, Kinematics, Loads};

/// The bit-rock interaction and its cutting history (what BitRock.fmu wraps). Opaque;
/// create with `dbtd_bitrock_create`, release with `dbtd_bitrock_free`. Same threading
/// rules as `dbtd_model`.
#[allow(non_camel_case_types)]
pub struct dbtd_bitrock(Handle<BitRock>);

opaque!(dbtd_bitrock, BitRock, "bitrock");

/// Kinematics of the bit centre, SI units (z down, theta unwrapped, rotation positive in
/// the top drive's direction). Set `struct_size = sizeof(dbtd_kinematics)`.
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct dbtd_kinematics {
    /// `sizeof(dbtd_kinematics)` as the caller compiled it.
    pub struct_size: usize,
    /// Lateral position, m.
    pub x: f64,
    /// Lateral position, m.
    pub y: f64,
    /// Axial position, m (down).
    pub z: f64,
    /// Rotation angle, rad.
    pub theta: f64,
    /// Lateral velocity, m/s.
    pub vx: f64,
    /// Lateral velocity, m/s.
    pub vy: f64,
    /// Axial velocity, m/s.
    pub vz: f64,
    /// Angular velocity, rad/s.
    pub omega: f64,
}

// SAFETY: repr(C), first field usize struct_size, only f64 fields.
unsafe impl SizedStruct for dbtd_kinematics {
    const MIN_SIZE: usize = std::mem::size_of::<dbtd_kinematics>();
    const NAME: &'static str = "dbtd_kinematics";
    fn set_size(&mut self, size: usize) {
        self.struct_size = size;
    }
}

/// Reads and checks a caller's kinematics.
///
/// # Safety
/// As [`read_sized`].
unsafe fn kinematics(ptr: *const dbtd_kinematics, what: &str) -> Result<Kinematics, Failure> {
    // SAFETY: forwarded from the caller.
    let k = unsafe { read_sized(ptr, what, dbtd_kinematics::default()) }?;
    let fields = [
        ("x", k.x),
        ("y", k.y),
        ("z", k.z),
        ("theta", k.theta),
        ("vx", k.vx),
        ("vy", k.vy),
        ("vz", k.vz),
        ("omega", k.omega),
    ];
    for (name, v) in fields {
        finite(&format!("{what}.{name}"), v)?;
    }
    Ok(Kinematics {
        x: k.x,
        y: k.y,
        z: k.z,
        theta: k.theta,
        vx: k.vx,
        vy: k.vy,
        vz: k.vz,
        omega: k.omega,
    })
}

/// Forces and torque of the bit on the rock (`dbtd_bitrock_evaluate`); the string feels
/// them with a minus sign. Set `struct_size = sizeof(dbtd_loads)`.
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct dbtd_loads {
    /// `sizeof(dbtd_loads)` as the caller compiled it.
    pub struct_size: usize,
    /// Lateral force, N.
    pub fx: f64,
    /// Lateral force, N.
    pub fy: f64,
    /// Axial force (weight on bit taken by the rock), N.
    pub fz: f64,
    /// Torque on bit, N m.
    pub tb: f64,
    /// 1 if the rotation is held stuck (zero speed, driving torque within the static
    /// range): the rig must keep the angular speed at zero this step.
    pub held_rotation: u32,
    /// 1 if the axial motion is held stuck: the rig must keep the axial speed at zero.
    pub held_axial: u32,
    /// Lower end of the static torque range at zero angular speed, N m.
    pub torque_min: f64,
    /// Upper end of the static torque range, N m.
    pub torque_max: f64,
    /// Lower end of the static axial force range at zero axial speed, N.
    pub force_min: f64,
    /// Upper end of the static axial force range, N.
    pub force_max: f64,
}

// SAFETY: repr(C), first field usize struct_size, only f64 and u32 fields.
unsafe impl SizedStruct for dbtd_loads {
    const MIN_SIZE: usize = std::mem::size_of::<dbtd_loads>();
    const NAME: &'static str = "dbtd_loads";
    fn set_size(&mut self, size: usize) {
        self.struct_size = size;
    }
}

impl dbtd_loads {
    fn from_core(l: &Loads) -> dbtd_loads {
        dbtd_loads {
            struct_size: 0,
            fx: l.fx,
            fy: l.fy,
            fz: l.fz,
            tb: l.tb,
            held_rotation: l.held_rotation as u32,
            held_axial: l.held_axial as u32,
            torque_min: l.torque_range[0],
            torque_max: l.torque_range[1],
            force_min: l.force_range[0],
            force_max: l.force_range[1],
        }
    }
}

/// Creates a bit-rock interaction from validated parameters, with the bit at rotation
/// angle `theta0` (rad) and axial position `z0` (m); its history matches `params.start`
/// (a steady helical bottom or a flat one). Writes the handle to `*bitrock` (NULL on
/// failure); the caller owns it. Only the rock, bit and history parameters matter (the
/// string's mass, stiffness and damping are not used).
///
/// # Safety
/// `params` points to a readable `dbtd_params` whose `struct_size` is set; `bitrock`
/// points to a writable `dbtd_bitrock *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_bitrock_create(
    params: *const dbtd_params,
    theta0: f64,
    z0: f64,
    bitrock: *mut *mut dbtd_bitrock,
) -> dbtd_status {
    guard("dbtd_bitrock_create", || {
        let out = try_out!(bitrock);
        // SAFETY: checked non-null.
        unsafe { clear(out) };
        // SAFETY: forwarded from the caller.
        let p = unsafe { dbtd_params::read_valid(params, "params") }?;
        if let Some(msg) = crate::model::bitrock::standalone_refusal(&p) {
            return Err(Failure::new(
                dbtd_status::ParamOutOfRange,
                format!("params: {msg}"),
            ));
        }
        finite("theta0", theta0)?;
        finite("z0", z0)?;
        // SAFETY: checked non-null.
        unsafe { give(out, BitRock::new(p, theta0, z0)) };
        Ok(())
    })
}

/// Releases a bit-rock interaction. NULL is accepted and does nothing.
///
/// # Safety
/// `bitrock` is NULL or a live handle from this library, not in use by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_bitrock_free(bitrock: *mut dbtd_bitrock) {
    // SAFETY: forwarded from the caller.
    unsafe { handle::free("dbtd_bitrock_free", bitrock) }
}

/// Writes an independent copy of `bitrock` (history included) to `*copy` (NULL on
/// failure); the caller owns it.
///
/// # Safety
/// `bitrock` is a live handle; `copy` points to a writable `dbtd_bitrock *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_bitrock_clone(
    bitrock: *const dbtd_bitrock,
    copy: *mut *mut dbtd_bitrock,
) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    unsafe { handle::export_clone("dbtd_bitrock_clone", bitrock, copy) }
}

/// The loads at the kinematics `*kin`, against the current history (which this call does
/// not change). `f_drive` (N, down) and `t_drive` (N m) are the axial force and the torque
/// the string applies to the bit; they decide the stuck phase at zero speed (see
/// `dbtd_loads.held_rotation`). Writes the result to `*loads`.
///
/// # Safety
/// `bitrock` is a live handle; `kin` points to a readable `dbtd_kinematics` and `loads` to
/// a writable `dbtd_loads`, each with `struct_size` set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_bitrock_evaluate(
    bitrock: *const dbtd_bitrock,
    kin: *const dbtd_kinematics,
    f_drive: f64,
    t_drive: f64,
    loads: *mut dbtd_loads,
) -> dbtd_status {
    guard("dbtd_bitrock_evaluate", || {
        let b = try_ref!(bitrock).get()?;
        // SAFETY: forwarded from the caller.
        let k = unsafe { kinematics(kin, "kin") }?;
        finite("f_drive", f_drive)?;
        finite("t_drive", t_drive)?;
        let l = b.evaluate(&k).resolve(k.omega, k.vz, f_drive, t_drive);
        // SAFETY: forwarded from the caller.
        unsafe { write_sized(loads, "loads", dbtd_loads::from_core(&l)) }
    })
}

/// The axial (`d_a`) and lateral (`d_l`) depth of cut of each blade at `*kin`, m, as
/// `dbtd_model_blade_depths` (same buffer rules; `-INFINITY` = no wall).
///
/// # Safety
/// `bitrock` is a live handle; `kin` points to a readable `dbtd_kinematics`; `d_a` and
/// `d_l` point to `capacity` writable doubles (or are NULL with `capacity` 0); `n_blades`
/// points to a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_bitrock_depths(
    bitrock: *const dbtd_bitrock,
    kin: *const dbtd_kinematics,
    d_a: *mut f64,
    d_l: *mut f64,
    capacity: usize,
    n_blades: *mut usize,
) -> dbtd_status {
    guard("dbtd_bitrock_depths", || {
        let b = try_ref!(bitrock).get()?;
        // SAFETY: forwarded from the caller.
        let k = unsafe { kinematics(kin, "kin") }?;
        let n_out = try_out!(n_blades);
        let out_a = try_slice_mut!(d_a, capacity);
        let out_l = try_slice_mut!(d_l, capacity);
        let c = b.evaluate(&k);
        write_depths(&c.d_a[..c.n], &c.d_l[..c.n], out_a, out_l, n_out)
    })
}

/// Commits an accepted step of the bit from `*from` to `*to` into the cutting history:
/// the only call that changes it. The interaction that acted during the step is the one
/// at `*from` against the history before this call (what `dbtd_bitrock_evaluate` at
/// `*from` reported). Call it once per step, in order, after the rig has accepted the
/// step.
///
/// # Safety
/// `bitrock` is a live handle not in use by another thread; `from` and `to` point to
/// readable `dbtd_kinematics` with `struct_size` set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_bitrock_commit(
    bitrock: *mut dbtd_bitrock,
    from: *const dbtd_kinematics,
    to: *const dbtd_kinematics,
) -> dbtd_status {
    guard("dbtd_bitrock_commit", || {
        let h = try_mut!(bitrock);
        // SAFETY: forwarded from the caller.
        let k0 = unsafe { kinematics(from, "from") }?;
        // SAFETY: forwarded from the caller.
        let k1 = unsafe { kinematics(to, "to") }?;
        h.with_mut(|b| {
            let acting = b.evaluate(&k0);
            b.commit(&k0, &k1, &acting)
                .map(|_| ())
                .map_err(|e| Failure::new(dbtd_status::InvalidArgument, e.to_string()))
        })
    })
}

/// The lateral contact record of the committed steps: writes to `*events` the contact
/// events so far (a blade out of lateral contact coming into contact at the end of a
/// committed step, counted as `dbtd_model` and BitRock.fmu count them) and to
/// `*blades_in_contact` the blades in lateral contact at the last committed position.
/// Appended in 1.3.
///
/// # Safety
/// `bitrock` is a live handle; `events` points to a writable `uint64_t` and
/// `blades_in_contact` to a writable `uint32_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_bitrock_contacts(
    bitrock: *const dbtd_bitrock,
    events: *mut u64,
    blades_in_contact: *mut u32,
) -> dbtd_status {
    guard("dbtd_bitrock_contacts", || {
        let b = try_ref!(bitrock).get()?;
        let out = (try_out!(events), try_out!(blades_in_contact));
        let record = (b.contact_events(), b.in_contact().count_ones());
        // SAFETY: both checked non-null; the caller promises they are writable.
        unsafe {
            out.0.write(record.0);
            out.1.write(record.1);
        }
        Ok(())
    })
}

/// Writes the size in bytes of the interaction's state to `*size`.
///
/// # Safety
/// `bitrock` is a live handle; `size` points to a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_bitrock_state_size(
    bitrock: *const dbtd_bitrock,
    size: *mut usize,
) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    unsafe { handle::export_state_size("dbtd_bitrock_state_size", bitrock, size) }
}

/// Writes the interaction's whole state (parameters and history) into `buf`, with the
/// rules of `dbtd_model_save_state` (snapshot kind "bit-rock": a model refuses it).
///
/// # Safety
/// `bitrock` is a live handle; `buf` points to `capacity` writable bytes (or is NULL with
/// `capacity` 0); `size` points to a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_bitrock_save_state(
    bitrock: *const dbtd_bitrock,
    buf: *mut u8,
    capacity: usize,
    size: *mut usize,
) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    unsafe { handle::export_save_state("dbtd_bitrock_save_state", bitrock, buf, capacity, size) }
}

/// Replaces the interaction behind `bitrock` by the state in `buf` (written by
/// `dbtd_bitrock_save_state`); unchanged on any `DBTD_STATUS_STATE_*` error.
///
/// # Safety
/// `bitrock` is a live handle not in use by another thread; `buf` points to `size`
/// readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_bitrock_restore_state(
    bitrock: *mut dbtd_bitrock,
    buf: *const u8,
    size: usize,
) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    unsafe { handle::export_restore_state("dbtd_bitrock_restore_state", bitrock, buf, size) }
}
