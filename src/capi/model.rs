//! The whole model behind an opaque handle: create, step, inputs, outputs, per-blade
//! depths, state save and restore, clone, free.

use super::boundary::{
    CResult, Failure, SizedStruct, finite, guard, try_mut, try_out, try_ref, try_slice_mut,
    write_sized,
};
use super::dbtd_status;
use super::handle::{self, Handle, clear, give, opaque};
use super::params::{dbtd_params, write_params};
use crate::model::num::Num;
use crate::model::{Model, Outputs};

/// An instance of the whole model (string, bit and bit-rock history). Opaque: create it
/// with `dbtd_model_create`, `dbtd_model_clone` or `dbtd_model_from_state`, release it
/// with `dbtd_model_free`. A handle may be used from any thread, one thread at a time;
/// distinct handles are independent and may run in parallel.
#[allow(non_camel_case_types)]
pub struct dbtd_model(Handle<Model>);

opaque!(dbtd_model, Model, "model");

/// Every output of the model at its current time, SI units (`dbtd_model_outputs`). Set
/// `struct_size = sizeof(dbtd_outputs)` before the call (a program built against 1.5 or
/// earlier passes its smaller size and gets the fields it knows).
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct dbtd_outputs {
    /// `sizeof(dbtd_outputs)` as the caller compiled it.
    pub struct_size: usize,
    /// Time, s.
    pub time: f64,
    /// Lateral position of the bit centre, m.
    pub x: f64,
    /// Lateral position of the bit centre, m.
    pub y: f64,
    /// Axial position of the bit, m (down).
    pub z: f64,
    /// Rotation angle of the bit, rad (unwrapped).
    pub theta: f64,
    /// Lateral velocity, m/s.
    pub vx: f64,
    /// Lateral velocity, m/s.
    pub vy: f64,
    /// Axial velocity, m/s (down).
    pub vz: f64,
    /// Angular velocity, rad/s.
    pub omega: f64,
    /// Bit speed, r/min.
    pub rpm: f64,
    /// Lateral force of the bit on the rock, N.
    pub fx: f64,
    /// Lateral force of the bit on the rock, N.
    pub fy: f64,
    /// Weight on bit taken by the rock, N.
    pub wob: f64,
    /// Torque on bit, N m.
    pub tob: f64,
    /// Torque the string applies at the top drive, N m.
    pub top_torque: f64,
    /// Axial force of the string's spring and damper on the bit, N (down).
    pub string_force: f64,
    /// Lateral contact events so far.
    pub contact_events: u64,
    /// Blades currently in lateral contact.
    pub blades_in_contact: u32,
    /// 1 if the rotation is stuck, else 0.
    pub stuck: u32,
    /// 1 if the axial motion is stuck, else 0.
    pub stuck_axial: u32,
    /// Number of blades (the length of the per-blade depth arrays).
    pub n_blades: u32,
    /// 1 if the rigid lateral wall (`lateral_stick = 1`) holds the bit centre, else 0.
    /// Appended in 1.6.
    pub stuck_lateral: u32,
    /// Always 0: fills the struct to its 8-byte alignment, so that no byte the library
    /// writes is undefined. Appended in 1.6.
    pub reserved: u32,
}

// SAFETY: repr(C), first field usize struct_size, only f64, u64 and u32 fields.
unsafe impl SizedStruct for dbtd_outputs {
    // 1.5 and earlier ended before `stuck_lateral`.
    const MIN_SIZE: usize = std::mem::offset_of!(dbtd_outputs, stuck_lateral);
    const NAME: &'static str = "dbtd_outputs";
    fn set_size(&mut self, size: usize) {
        self.struct_size = size;
    }
}

impl dbtd_outputs {
    fn from_core(o: &Outputs, n_blades: u32) -> dbtd_outputs {
        let k = &o.kin;
        dbtd_outputs {
            struct_size: 0,
            time: o.time,
            x: k.x,
            y: k.y,
            z: k.z,
            theta: k.theta,
            vx: k.vx,
            vy: k.vy,
            vz: k.vz,
            omega: k.omega,
            rpm: o.rpm,
            fx: o.fx,
            fy: o.fy,
            wob: o.wob,
            tob: o.tob,
            top_torque: o.top_torque,
            string_force: o.string_force,
            contact_events: o.contact_events,
            blades_in_contact: o.blades_in_contact,
            stuck: o.stuck as u32,
            stuck_axial: o.stuck_axial as u32,
            n_blades,
            stuck_lateral: o.stuck_lateral as u32,
            reserved: 0,
        }
    }
}

/// Largest top-drive speed `dbtd_model_set_inputs` accepts, rad/s (the bound of the
/// `omega0` parameter, 955 r/min).
pub const MAX_INPUT_OMEGA0: f64 = 100.0;
/// Largest hook speed `dbtd_model_set_inputs` accepts, m/s (3600 m/h, 50 times a fast
/// rate of penetration).
pub const MAX_INPUT_V0: f64 = 1.0;
/// Largest weight on bit `dbtd_model_set_inputs` accepts, N (1000 t).
pub const MAX_INPUT_W0: f64 = 1e7;

/// Refuses a non-finite input (`NotFinite`) or one beyond its bound in magnitude
/// (`InvalidArgument`), naming it.
fn input_in_range(name: &str, value: f64, max: f64, unit: &str) -> CResult {
    finite(name, value)?;
    if value.abs() > max {
        return Err(Failure::new(
            dbtd_status::InvalidArgument,
            format!(
                "input `{name}` = {} {unit} is beyond the accepted range -{max}..={max} {unit}",
                Num(value)
            ),
        ));
    }
    Ok(())
}

/// The C outputs of a model, refused with `OutputNotFinite` if any is NaN or infinite.
fn honest_outputs(m: &Model) -> Result<dbtd_outputs, Failure> {
    let o = dbtd_outputs::from_core(&m.outputs(), m.params().n_blades);
    let values = [
        ("time", o.time),
        ("x", o.x),
        ("y", o.y),
        ("z", o.z),
        ("theta", o.theta),
        ("vx", o.vx),
        ("vy", o.vy),
        ("vz", o.vz),
        ("omega", o.omega),
        ("rpm", o.rpm),
        ("fx", o.fx),
        ("fy", o.fy),
        ("wob", o.wob),
        ("tob", o.tob),
        ("top_torque", o.top_torque),
        ("string_force", o.string_force),
    ];
    match values.iter().find(|(_, v)| !v.is_finite()) {
        None => Ok(o),
        Some((name, v)) => Err(Failure::new(
            dbtd_status::OutputNotFinite,
            format!(
                "output {name} would be {v} at t = {} s: the model's values are too large",
                Num(o.time)
            ),
        )),
    }
}

/// Copies per-blade depths into caller arrays, or reports the length needed.
pub(crate) fn write_depths(
    d_a: &[f64],
    d_l: &[f64],
    out_a: &mut [f64],
    out_l: &mut [f64],
    n_blades: *mut usize,
) -> CResult {
    let n = d_a.len();
    // SAFETY: the callers checked `n_blades` non-null; the caller promises it is writable.
    unsafe { n_blades.write(n) };
    if out_a.len() < n {
        return Err(Failure::new(
            dbtd_status::BufferTooSmall,
            format!(
                "the depth arrays hold {} values, the bit has {n} blades",
                out_a.len()
            ),
        ));
    }
    out_a[..n].copy_from_slice(d_a);
    out_l[..n].copy_from_slice(d_l);
    Ok(())
}

/// Creates a model at t = 0 from validated parameters and writes its handle to `*model`
/// (NULL on failure). The caller owns the handle and releases it with `dbtd_model_free`.
/// Returns a `DBTD_STATUS_PARAM_*` status if the parameters are refused.
///
/// # Safety
/// `params` points to a readable `dbtd_params` whose `struct_size` is set; `model` points
/// to a writable `dbtd_model *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_create(
    params: *const dbtd_params,
    model: *mut *mut dbtd_model,
) -> dbtd_status {
    guard("dbtd_model_create", || {
        let out = try_out!(model);
        // SAFETY: checked non-null.
        unsafe { clear(out) };
        // SAFETY: forwarded from the caller.
        let p = unsafe { dbtd_params::read_valid(params, "params") }?;
        let m = Model::new(p)?;
        honest_outputs(&m).map_err(|f| {
            Failure::new(
                f.status,
                format!(
                    "the parameters give a non-finite initial state: {}",
                    f.message
                ),
            )
        })?;
        // SAFETY: checked non-null.
        unsafe { give(out, m) };
        Ok(())
    })
}

/// Releases a model. NULL is accepted and does nothing. The handle must not be used
/// afterwards.
///
/// # Safety
/// `model` is NULL or a handle from this library not yet freed, not in use by another
/// thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_free(model: *mut dbtd_model) {
    // SAFETY: forwarded from the caller.
    unsafe { handle::free("dbtd_model_free", model) }
}

/// Writes to `*copy` a new, independent handle with the same parameters, state, inputs
/// and history as `model` (NULL on failure); the caller owns it.
///
/// # Safety
/// `model` is a live handle; `copy` points to a writable `dbtd_model *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_clone(
    model: *const dbtd_model,
    copy: *mut *mut dbtd_model,
) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    unsafe { handle::export_clone("dbtd_model_clone", model, copy) }
}

/// Writes the model's parameters to `*params`.
///
/// # Safety
/// `model` is a live handle; `params` points to a writable `dbtd_params` whose
/// `struct_size` is set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_params(
    model: *const dbtd_model,
    params: *mut dbtd_params,
) -> dbtd_status {
    guard("dbtd_model_params", || {
        let m = try_ref!(model).get()?;
        // SAFETY: forwarded from the caller.
        unsafe { write_params(params, "params", m.params()) }
    })
}

/// Sets constant inputs from the current time on: top-drive speed `omega0` (rad/s), hook
/// speed `v0` (m/s, down) and weight on bit `w0` (N). `DBTD_STATUS_NOT_FINITE` for a NaN
/// or infinite input, `DBTD_STATUS_INVALID_ARGUMENT` for one beyond its range (|omega0| <=
/// 100 rad/s, |v0| <= 1 m/s, |w0| <= 1e7 N); the inputs are then unchanged.
///
/// # Safety
/// `model` is a live handle not in use by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_set_inputs(
    model: *mut dbtd_model,
    omega0: f64,
    v0: f64,
    w0: f64,
) -> dbtd_status {
    guard("dbtd_model_set_inputs", || {
        let h = try_mut!(model);
        input_in_range("omega0", omega0, MAX_INPUT_OMEGA0, "rad/s")?;
        input_in_range("v0", v0, MAX_INPUT_V0, "m/s")?;
        input_in_range("w0", w0, MAX_INPUT_W0, "N")?;
        h.with_mut(|m| Ok(m.set_inputs(omega0, v0, w0)?))
    })
}

/// Advances the model by `duration` seconds (finite, > 0): whole internal steps of the
/// parameter `dt`, then one partial step for any remainder. On `DBTD_STATUS_STEP_FAILED`,
/// `DBTD_STATUS_LATERAL_RUNAWAY` or `DBTD_STATUS_AXIAL_RUNAWAY` the model stays at the last
/// good internal step (`dbtd_model_time` tells which).
///
/// # Safety
/// `model` is a live handle not in use by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_advance(model: *mut dbtd_model, duration: f64) -> dbtd_status {
    guard("dbtd_model_advance", || {
        let m = try_mut!(model);
        finite("duration", duration)?;
        m.with_mut(|m| Ok(m.advance(duration)?))
    })
}

/// Advances the model to the time `t` (s), which must not lie before the model's time
/// (`t` equal to it does nothing). Steps as `dbtd_model_advance`; times reached by whole
/// internal steps are bitwise the same however the calls were grouped.
///
/// # Safety
/// `model` is a live handle not in use by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_advance_to(model: *mut dbtd_model, t: f64) -> dbtd_status {
    guard("dbtd_model_advance_to", || {
        let m = try_mut!(model);
        finite("t", t)?;
        m.with_mut(|m| {
            let now = m.time();
            if t < now - 1e-6 * m.params().dt {
                return Err(Failure::new(
                    dbtd_status::BadDuration,
                    format!(
                        "target time {} s lies before the model's time {} s",
                        Num(t),
                        Num(now)
                    ),
                ));
            }
            Ok(m.advance_to(t)?)
        })
    })
}

/// Takes one internal step of the parameter `dt`.
///
/// # Safety
/// `model` is a live handle not in use by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_step(model: *mut dbtd_model) -> dbtd_status {
    guard("dbtd_model_step", || {
        try_mut!(model).with_mut(|m| Ok(m.step()?))
    })
}

/// Writes the model's time (s) to `*time`.
///
/// # Safety
/// `model` is a live handle; `time` points to a writable `double`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_time(model: *const dbtd_model, time: *mut f64) -> dbtd_status {
    guard("dbtd_model_time", || {
        let m = try_ref!(model).get()?;
        let time = try_out!(time);
        // SAFETY: checked non-null; the caller promises it is writable.
        unsafe { time.write(m.time()) };
        Ok(())
    })
}

/// Writes every output at the model's current time to `*outputs`;
/// `DBTD_STATUS_OUTPUT_NOT_FINITE` (nothing written) if one would be NaN or infinite.
///
/// # Safety
/// `model` is a live handle; `outputs` points to a writable `dbtd_outputs` whose
/// `struct_size` is set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_outputs(
    model: *const dbtd_model,
    outputs: *mut dbtd_outputs,
) -> dbtd_status {
    guard("dbtd_model_outputs", || {
        let m = try_ref!(model).get()?;
        let o = honest_outputs(m)?;
        // SAFETY: forwarded from the caller.
        unsafe { write_sized(outputs, "outputs", o) }
    })
}

/// Writes the axial (`d_a`) and lateral (`d_l`) depth of cut of each blade at the current
/// time, m, into arrays of `capacity` doubles, and the blade count to `*n_blades`. A
/// lateral depth of `-INFINITY` means the blade faces no wall (or lateral cutting is off).
/// If `capacity` is below the blade count, nothing is copied and
/// `DBTD_STATUS_BUFFER_TOO_SMALL` is returned (the arrays may be NULL when `capacity` is
/// 0, to ask for the count).
///
/// # Safety
/// `model` is a live handle; `d_a` and `d_l` each point to `capacity` writable doubles
/// (or are NULL with `capacity` 0); `n_blades` points to a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_blade_depths(
    model: *const dbtd_model,
    d_a: *mut f64,
    d_l: *mut f64,
    capacity: usize,
    n_blades: *mut usize,
) -> dbtd_status {
    guard("dbtd_model_blade_depths", || {
        let m = try_ref!(model).get()?;
        let n_out = try_out!(n_blades);
        let out_a = try_slice_mut!(d_a, capacity);
        let out_l = try_slice_mut!(d_l, capacity);
        let c = m.contact();
        let n = m.params().n_blades as usize;
        write_depths(&c.d_a[..n], &c.d_l[..n], out_a, out_l, n_out)
    })
}

/// Writes the size in bytes of the model's state (as `dbtd_model_save_state` would write
/// it now) to `*size`.
///
/// # Safety
/// `model` is a live handle; `size` points to a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_state_size(
    model: *const dbtd_model,
    size: *mut usize,
) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    unsafe { handle::export_state_size("dbtd_model_state_size", model, size) }
}

/// Writes the model's whole state (parameters, state, inputs, history) into `buf` in the
/// core's versioned, checksummed snapshot format (the same bytes as the FMU's serialized
/// state), and its length to `*size`. If `capacity` is too small, nothing is copied,
/// `*size` gets the size needed and `DBTD_STATUS_BUFFER_TOO_SMALL` is returned (`buf` may
/// be NULL when `capacity` is 0).
///
/// # Safety
/// `model` is a live handle; `buf` points to `capacity` writable bytes (or is NULL with
/// `capacity` 0); `size` points to a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_save_state(
    model: *const dbtd_model,
    buf: *mut u8,
    capacity: usize,
    size: *mut usize,
) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    unsafe { handle::export_save_state("dbtd_model_save_state", model, buf, capacity, size) }
}

/// Replaces the whole model behind `model` (parameters included) by the state in the
/// `size` bytes at `buf`, written by `dbtd_model_save_state` (a longer buffer is accepted:
/// the bytes after the state's declared length are ignored). Truncated, altered or foreign
/// bytes are refused with a `DBTD_STATUS_STATE_*` status, and the model is then unchanged.
///
/// # Safety
/// `model` is a live handle not in use by another thread; `buf` points to `size` readable
/// bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_restore_state(
    model: *mut dbtd_model,
    buf: *const u8,
    size: usize,
) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    unsafe { handle::export_restore_state("dbtd_model_restore_state", model, buf, size) }
}

/// Creates a new model from a state written by `dbtd_model_save_state` and writes its
/// handle to `*model` (NULL on failure); the caller owns it.
///
/// # Safety
/// `buf` points to `size` readable bytes; `model` points to a writable `dbtd_model *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_model_from_state(
    buf: *const u8,
    size: usize,
    model: *mut *mut dbtd_model,
) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    unsafe { handle::export_from_state("dbtd_model_from_state", buf, size, model) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;

    fn fast() -> Params {
        Params {
            angular_nodes: 720,
            regen_order: 2,
            ..Params::default()
        }
    }

    #[test]
    fn a_panic_inside_a_handle_call_poisons_the_handle() {
        let mut h = dbtd_model(Handle::new(Model::new(fast()).unwrap()));
        let s = guard("dbtd_test", || {
            h.with_mut(|_| -> Result<(), Failure> { panic!("inside") })
        });
        assert_eq!(s, dbtd_status::Panic);
        // SAFETY: a live handle on the stack; the call does not free it.
        let s = unsafe { dbtd_model_step(&mut h) };
        assert_eq!(s, dbtd_status::HandlePoisoned);
        let mut t = 0.0;
        // SAFETY: as above.
        assert_eq!(
            unsafe { dbtd_model_time(&h, &mut t) },
            dbtd_status::HandlePoisoned
        );
    }

    #[test]
    fn a_handle_is_send() {
        fn is_send<T: Send>() {}
        is_send::<dbtd_model>();
        is_send::<super::super::bitrock::dbtd_bitrock>();
    }
}
