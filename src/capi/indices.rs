//! Vibration indices over series the caller recorded: dominant frequency, the
//! stick-slip indices SSI and SSFI, LVII and the whirl direction.

use super::boundary::{Failure, SizedStruct, finite, guard, try_out, try_slice, write_sized};
use super::dbtd_status;
use crate::model::indices::{self, Cycles, Whirl};
use crate::model::num::Num;

/// Checks a recorded series: every sample finite.
fn samples<'a>(name: &str, s: &'a [f64]) -> Result<&'a [f64], Failure> {
    if let Some(i) = s.iter().position(|v| !v.is_finite()) {
        return Err(Failure::new(
            dbtd_status::NotFinite,
            format!("sample {i} of `{name}` is {} (not a finite number)", s[i]),
        ));
    }
    Ok(s)
}

/// Refuses a result that is not a finite number, naming what made it so.
fn finite_result(what: &str, v: f64, cause: &str) -> Result<f64, Failure> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Failure::new(
            dbtd_status::InvalidArgument,
            format!("{what} would be {v} (not a finite number): {cause}"),
        ))
    }
}

fn positive(name: &str, v: f64) -> Result<f64, Failure> {
    finite(name, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(Failure::new(
            dbtd_status::InvalidArgument,
            format!("argument `{name}` = {} must be greater than zero", Num(v)),
        ))
    }
}

/// Writes to `*frequency` the dominant frequency (Hz) of the `n` samples of `signal`,
/// taken every `dt` seconds: the largest peak of its amplitude spectrum with the mean
/// removed, refined between bins; 0 for a constant signal or fewer than 4 samples.
///
/// # Safety
/// `signal` points to `n` readable doubles (or is NULL with `n` 0); `frequency` points to
/// a writable `double`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_dominant_frequency(
    signal: *const f64,
    n: usize,
    dt: f64,
    frequency: *mut f64,
) -> dbtd_status {
    guard("dbtd_dominant_frequency", || {
        let s = samples("signal", try_slice!(signal, n))?;
        let out = try_out!(frequency);
        positive("dt", dt)?;
        let f = finite_result(
            "the frequency",
            indices::dominant_frequency(s, dt),
            "`dt` is too small for the number of samples",
        )?;
        // SAFETY: checked non-null; the caller promises it is writable.
        unsafe { out.write(f) };
        Ok(())
    })
}

/// Stick-slip indices of a recorded angular speed (`dbtd_stick_slip_indices`). Set
/// `struct_size = sizeof(dbtd_stick_slip)`.
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct dbtd_stick_slip {
    /// `sizeof(dbtd_stick_slip)` as the caller compiled it.
    pub struct_size: usize,
    /// Complete torsional cycles in the window, floor(T f).
    pub cycles: u64,
    /// Stick-slip index (Eq. 17): mean over cycles of (max - min) speed / (2 omega0).
    pub ssi: f64,
    /// Stick-slip fluctuation index: coefficient of variation of the cycle maxima.
    pub ssfi: f64,
    /// SSFI as printed in Eq. 18 (sqrt(cycles) times `ssfi`).
    pub ssfi_printed: f64,
}

// SAFETY: repr(C), first field usize struct_size, only u64 and f64 fields.
unsafe impl SizedStruct for dbtd_stick_slip {
    const MIN_SIZE: usize = std::mem::size_of::<dbtd_stick_slip>();
    const NAME: &'static str = "dbtd_stick_slip";
    fn set_size(&mut self, size: usize) {
        self.struct_size = size;
    }
}

/// Computes SSI and SSFI of the `n` samples of the angular speed `omega` (rad/s, every
/// `dt` s), cut from its start into cycles of length 1/`frequency` (Hz; typically the
/// dominant frequency of `omega`), for the top-drive speed `omega0` (rad/s). Writes them
/// to `*result`. `dt`, `frequency` and `omega0` must be finite and positive, and
/// `frequency` at most the Nyquist frequency `1/(2 dt)`; `DBTD_STATUS_INVALID_ARGUMENT`
/// otherwise, and also when an index would not be a finite number.
///
/// # Safety
/// `omega` points to `n` readable doubles (or is NULL with `n` 0); `result` points to a
/// writable `dbtd_stick_slip` with `struct_size` set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_stick_slip_indices(
    omega: *const f64,
    n: usize,
    dt: f64,
    frequency: f64,
    omega0: f64,
    result: *mut dbtd_stick_slip,
) -> dbtd_status {
    guard("dbtd_stick_slip_indices", || {
        let s = samples("omega", try_slice!(omega, n))?;
        positive("dt", dt)?;
        positive("frequency", frequency)?;
        positive("omega0", omega0)?;
        let nyquist = 0.5 / dt;
        if frequency > nyquist {
            return Err(Failure::new(
                dbtd_status::InvalidArgument,
                format!(
                    "argument `frequency` = {frequency} Hz is above the Nyquist frequency \
                     1/(2 dt) = {nyquist} Hz of samples every {dt} s: a cycle needs two samples"
                ),
            ));
        }
        let c = Cycles::new(s, dt, frequency);
        let cause = "`omega0` is too small for the speed range";
        let r = dbtd_stick_slip {
            struct_size: 0,
            cycles: c.n as u64,
            ssi: finite_result("SSI", c.ssi(omega0), cause)?,
            ssfi: finite_result("SSFI", c.ssfi(), "the cycle maxima overflow")?,
            ssfi_printed: finite_result("SSFI", c.ssfi_printed(), "the cycle maxima overflow")?,
        };
        // SAFETY: forwarded from the caller.
        unsafe { write_sized(result, "result", r) }
    })
}

/// Writes to `*lvii` the lateral vibration intensity index (Eq. 19): `contact_events`
/// lateral contact events over a window of `window` seconds, per torsional cycle of
/// frequency `frequency` (Hz).
///
/// # Safety
/// `lvii` points to a writable `double`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_lvii(
    contact_events: u64,
    window: f64,
    frequency: f64,
    lvii: *mut f64,
) -> dbtd_status {
    guard("dbtd_lvii", || {
        let out = try_out!(lvii);
        positive("window", window)?;
        positive("frequency", frequency)?;
        let v = finite_result(
            "LVII",
            indices::lvii(contact_events, window, frequency),
            "`window` times `frequency` is too small",
        )?;
        // SAFETY: checked non-null; the caller promises it is writable.
        unsafe { out.write(v) };
        Ok(())
    })
}

/// Direction of the bit centre's whirl (`dbtd_whirl`).
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum dbtd_whirl_direction {
    /// Less than one turn of winding, either sense, about the hole axis.
    None = 0,
    /// The centre winds in the direction of rotation.
    Forward = 1,
    /// The centre winds against the rotation.
    Backward = 2,
    /// The centre winds both ways, neither sense carrying three quarters of the winding.
    /// Appended in 1.3.
    Mixed = 3,
}

/// Classifies the whirl of the recorded centre trajectory (`x`, `y`, `n` samples each, m)
/// for a bit turning with the sign of `rotation`: writes a `dbtd_whirl_direction` value to
/// `*direction` and the net turns about the hole axis (positive counter-clockwise) to
/// `*turns`.
///
/// # Safety
/// `x` and `y` point to `n` readable doubles each (or are NULL with `n` 0); `direction`
/// and `turns` point to writable values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_whirl(
    x: *const f64,
    y: *const f64,
    n: usize,
    rotation: f64,
    direction: *mut u32,
    turns: *mut f64,
) -> dbtd_status {
    guard("dbtd_whirl", || {
        let xs = samples("x", try_slice!(x, n))?;
        let ys = samples("y", try_slice!(y, n))?;
        finite("rotation", rotation)?;
        let direction = try_out!(direction);
        let turns = try_out!(turns);
        let (w, t) = indices::whirl(xs, ys, rotation);
        let d = match w {
            Whirl::None => dbtd_whirl_direction::None,
            Whirl::Forward => dbtd_whirl_direction::Forward,
            Whirl::Backward => dbtd_whirl_direction::Backward,
            Whirl::Mixed => dbtd_whirl_direction::Mixed,
        };
        // SAFETY: both checked non-null; the caller promises they are writable.
        unsafe {
            direction.write(d as u32);
            turns.write(t);
        }
        Ok(())
    })
}
