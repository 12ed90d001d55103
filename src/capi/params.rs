//! Parameters: the `dbtd_params` struct, defaults, access by name, validation and the
//! parameter table.

use super::boundary::{
    CResult, Failure, SizedStruct, guard, read_sized, try_out, try_str, write_sized,
};
use super::dbtd_status;
use crate::model::{AxialDrive, ModelKind, PARAMETERS, ParamKind, Params, StartMode};
use std::ffi::{CString, c_char};
use std::sync::OnceLock;

/// Which model runs (`dbtd_params.model`).
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum dbtd_model_kind {
    /// 4-DOF drill-bit time-delay model (axial profile, lateral trajectory history).
    Dbtd = 0,
    /// Axial-torsional RGD model (single state-dependent delay, no lateral motion).
    Rgd = 1,
}

/// How the history is initialised at t = 0 (`dbtd_params.start`).
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum dbtd_start_mode {
    /// As if the bit had been drilling steadily at the nominal inputs.
    Steady = 0,
    /// From rest on a flat bottom.
    Rest = 1,
}

/// What the hook imposes on the axial motion (`dbtd_params.axial_drive`).
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum dbtd_axial_drive {
    /// The hook moves at the speed v0 (the paper's Eq. 1); W0 is the static weight the
    /// string carries at t = 0 and the weight on bit follows from the rock.
    Rop = 0,
    /// The hook load is held so that the bit carries W0; the rate of penetration follows
    /// from the rock and v0 is not used.
    Wob = 1,
}

/// The kind of value a parameter holds (`dbtd_param_info.kind`).
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum dbtd_param_kind {
    /// A real number in SI units.
    Real = 0,
    /// A whole number (stored as `uint32_t` in `dbtd_params`).
    Integer = 1,
    /// A switch, 0 or 1 (stored as `uint32_t` in `dbtd_params`).
    Boolean = 2,
}

/// All model parameters, SI units, in the order of the parameter table
/// (`dbtd_param_info_at`). Set `struct_size = sizeof(dbtd_params)` before passing it to any
/// function, and fill it with `dbtd_params_default`. The fields and their meaning are
/// those of the parameter table; `dbtd_params_validate` checks them.
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct dbtd_params {
    /// `sizeof(dbtd_params)` as the caller compiled it.
    pub struct_size: usize,
    /// Equivalent mass of the string and bit, kg.
    pub m: f64,
    /// Equivalent moment of inertia, kg m^2.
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
    /// Bit gauge height, m.
    pub b: f64,
    /// Intrinsic specific energy of the rock, Pa.
    pub eps: f64,
    /// Contact strength of the rock, Pa.
    pub sigma: f64,
    /// Cutter face inclination, 1.
    pub zeta: f64,
    /// Bit-rock friction coefficient, 1.
    pub mu: f64,
    /// Bit geometry parameter, 1.
    pub gamma: f64,
    /// Wear-flat coefficient, 1.
    pub kappa: f64,
    /// Maximum axial wear-flat length, m.
    pub l_am: f64,
    /// Maximum lateral wear-flat length, m.
    pub l_lm: f64,
    /// Maximum axial depth of cut, m.
    pub d_ac: f64,
    /// Maximum lateral depth of cut, m.
    pub d_lc: f64,
    /// Penalty stiffness beyond the depth-of-cut limits, N/m.
    pub k_p: f64,
    /// Extra lateral contact damping, N s/m (an added option; the default 0 keeps the
    /// paper's Eq. 4).
    pub c_contact: f64,
    /// Number of blades, 1..16 (equally spaced unless `blade_angle_deg` places them).
    pub n_blades: u32,
    /// Regeneration order s of the lateral history, >= 1.
    pub regen_order: u32,
    /// Angular nodes per revolution of the histories, a multiple of `n_blades`.
    pub angular_nodes: u32,
    /// Internal fixed time step, s.
    pub dt: f64,
    /// A `dbtd_model_kind` value: 0 = DBTD, 1 = RGD.
    pub model: u32,
    /// Lateral cutting: 1 = on, 0 = off.
    pub lateral_cutting: u32,
    /// A `dbtd_start_mode` value: 0 = steady drilling, 1 = rest on a flat bottom.
    pub start: u32,
    /// Initial lateral offset of the bit centre, x, m.
    pub x0: f64,
    /// Initial lateral offset of the bit centre, y, m.
    pub y0: f64,
    /// Nominal top-drive speed (initial input), rad/s.
    pub omega0: f64,
    /// Nominal hook speed (initial input), m/s.
    pub v0: f64,
    /// Nominal weight on bit W0 (initial input), N.
    pub w0: f64,
    /// Damping ratio of the penalty collision (0 = elastic), -. Appended in 1.1: a caller
    /// built against 1.0 passes `struct_size = offsetof(dbtd_params, zeta_p)` and gets the
    /// default 1.
    pub zeta_p: f64,
    /// A `dbtd_axial_drive` value: 0 = imposed ROP (hook speed v0, W0 the static weight at
    /// t = 0), 1 = imposed WOB (W0 held on the bit, v0 unused). Appended in 1.3: a caller
    /// built against 1.1 or 1.2 passes `struct_size = offsetof(dbtd_params, axial_drive)`
    /// and gets the default 0.
    pub axial_drive: u32,
    /// Start perturbation of the bit speed added to omega0 at a steady start, rad/s.
    /// Appended in 1.3 (default 0.05); a struct of an earlier layout reads as 0, the
    /// unperturbed start that version had.
    pub omega_kick: f64,
    /// Angle of each blade from blade 1 in the direction of rotation, degrees (element i
    /// is blade i + 1, the parameter `blade_angle_deg[i + 1]`). All 0 (the default):
    /// equally spaced blades. Otherwise the first `n_blades` elements are the angles (the
    /// first 0, strictly increasing, below 360, each taken at the nearest angular node) and
    /// the rest are 0. Appended in 1.4: a caller built against 1.3 passes `struct_size =
    /// offsetof(dbtd_params, blade_angle_deg)` and gets equally spaced blades.
    pub blade_angle_deg: [f64; 16],
    /// The lateral sticking state: 1 = a blade at its lateral cutting limit meets a rigid
    /// wall and the bit centre sticks (at a collision, and by the face's friction while the
    /// rotation is stuck), 0 = the penalty collision of Eq. 9. Appended in 1.5 (default 0);
    /// a struct of an earlier layout reads as 0, the penalty wall that version had.
    pub lateral_stick: u32,
}

// `blade_angle_deg` holds one angle per blade slot.
const _: () = assert!(crate::model::MAX_BLADES == 16);

// SAFETY: repr(C), first field usize struct_size, only f64 and u32 fields.
unsafe impl SizedStruct for dbtd_params {
    /// The 1.0 layout ended before `zeta_p`: a caller built against it passes this size
    /// and gets the default for the fields it lacks.
    const MIN_SIZE: usize = std::mem::offset_of!(dbtd_params, zeta_p);
    const NAME: &'static str = "dbtd_params";
    fn set_size(&mut self, size: usize) {
        self.struct_size = size;
    }
}

impl dbtd_params {
    /// The C struct for core parameters.
    pub(crate) fn from_core(p: &Params) -> dbtd_params {
        dbtd_params {
            struct_size: std::mem::size_of::<dbtd_params>(),
            m: p.m,
            j: p.j,
            k_a: p.k_a,
            k_b: p.k_b,
            k_t: p.k_t,
            c_a: p.c_a,
            c_b: p.c_b,
            c_t: p.c_t,
            r: p.r,
            b: p.b,
            eps: p.eps,
            sigma: p.sigma,
            zeta: p.zeta,
            mu: p.mu,
            gamma: p.gamma,
            kappa: p.kappa,
            l_am: p.l_am,
            l_lm: p.l_lm,
            d_ac: p.d_ac,
            d_lc: p.d_lc,
            k_p: p.k_p,
            c_contact: p.c_contact,
            n_blades: p.n_blades,
            regen_order: p.regen_order,
            angular_nodes: p.angular_nodes,
            dt: p.dt,
            model: match p.model {
                ModelKind::Dbtd => dbtd_model_kind::Dbtd as u32,
                ModelKind::Rgd => dbtd_model_kind::Rgd as u32,
            },
            lateral_cutting: p.lateral_cutting as u32,
            start: match p.start {
                StartMode::Steady => dbtd_start_mode::Steady as u32,
                StartMode::Rest => dbtd_start_mode::Rest as u32,
            },
            x0: p.x0,
            y0: p.y0,
            omega0: p.omega0,
            v0: p.v0,
            w0: p.w0,
            zeta_p: p.zeta_p,
            axial_drive: match p.axial_drive {
                AxialDrive::Rop => dbtd_axial_drive::Rop as u32,
                AxialDrive::Wob => dbtd_axial_drive::Wob as u32,
            },
            omega_kick: p.omega_kick,
            blade_angle_deg: p.blade_angles_deg,
            lateral_stick: p.lateral_stick as u32,
        }
    }

    /// Core parameters from the C struct. The switch and choice fields are checked here
    /// (through the core's own kind check); the physical checks are `Params::validate`.
    pub(crate) fn to_core(self) -> Result<Params, Failure> {
        let c = &self;
        let mut p = Params {
            m: c.m,
            j: c.j,
            k_a: c.k_a,
            k_b: c.k_b,
            k_t: c.k_t,
            c_a: c.c_a,
            c_b: c.c_b,
            c_t: c.c_t,
            r: c.r,
            b: c.b,
            eps: c.eps,
            sigma: c.sigma,
            zeta: c.zeta,
            mu: c.mu,
            gamma: c.gamma,
            kappa: c.kappa,
            l_am: c.l_am,
            l_lm: c.l_lm,
            d_ac: c.d_ac,
            d_lc: c.d_lc,
            k_p: c.k_p,
            c_contact: c.c_contact,
            n_blades: c.n_blades,
            regen_order: c.regen_order,
            angular_nodes: c.angular_nodes,
            dt: c.dt,
            x0: c.x0,
            y0: c.y0,
            omega0: c.omega0,
            v0: c.v0,
            w0: c.w0,
            zeta_p: c.zeta_p,
            omega_kick: c.omega_kick,
            blade_angles_deg: c.blade_angle_deg,
            ..Params::default()
        };
        p.set("model", c.model as f64)?;
        p.set("axial_drive", c.axial_drive as f64)?;
        p.set("lateral_cutting", c.lateral_cutting as f64)?;
        p.set("start", c.start as f64)?;
        p.set("lateral_stick", c.lateral_stick as f64)?;
        Ok(p)
    }

    /// Reads a caller's struct (any accepted size) into core parameters, unvalidated.
    ///
    /// # Safety
    /// As [`read_sized`].
    pub(crate) unsafe fn read(ptr: *const dbtd_params, what: &str) -> Result<Params, Failure> {
        let defaults = dbtd_params::from_core(&Params::default());
        // SAFETY: forwarded from the caller.
        let mut c = unsafe { read_sized(ptr, what, defaults) }?;
        if c.struct_size <= std::mem::offset_of!(dbtd_params, axial_drive) {
            // A program built before 1.3 keeps the start it had: no kick.
            c.omega_kick = 0.0;
        }
        if c.struct_size <= std::mem::offset_of!(dbtd_params, lateral_stick) {
            // A program built before 1.5 keeps the penalty wall it had.
            c.lateral_stick = 0;
        }
        c.to_core()
    }

    /// Reads a caller's struct and validates it.
    ///
    /// # Safety
    /// As [`read_sized`].
    pub(crate) unsafe fn read_valid(
        ptr: *const dbtd_params,
        what: &str,
    ) -> Result<Params, Failure> {
        // SAFETY: forwarded from the caller.
        let p = unsafe { dbtd_params::read(ptr, what) }?;
        p.validate()?;
        Ok(p)
    }
}

/// Writes core parameters into a caller's struct.
///
/// # Safety
/// As [`write_sized`].
pub(crate) unsafe fn write_params(ptr: *mut dbtd_params, what: &str, p: &Params) -> CResult {
    // SAFETY: forwarded from the caller.
    unsafe { write_sized(ptr, what, dbtd_params::from_core(p)) }
}

/// Fills `*params` with the default parameters (the paper's values, SI units): 40 r/min,
/// 18 m/h, 50 kN, DBTD with lateral cutting, steady start.
///
/// # Safety
/// `params` points to a writable `dbtd_params` whose `struct_size` is set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_params_default(params: *mut dbtd_params) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    guard("dbtd_params_default", || unsafe {
        write_params(params, "params", &Params::default())
    })
}

/// Checks `*params` with the core's rules. Returns `DBTD_STATUS_OK` or the status of the
/// first problem found (`DBTD_STATUS_PARAM_*`), with a message naming the parameter and
/// its value.
///
/// # Safety
/// `params` points to a readable `dbtd_params` whose `struct_size` is set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_params_validate(params: *const dbtd_params) -> dbtd_status {
    // SAFETY: forwarded from the caller.
    guard("dbtd_params_validate", || {
        unsafe { dbtd_params::read_valid(params, "params") }.map(drop)
    })
}

/// Sets the parameter called `name` (as in the parameter table, e.g. `"k_t"`) to `value`.
/// Integer and switch parameters take whole numbers (switches 0 or 1). Only the value's
/// kind is checked here; `dbtd_params_validate` and `dbtd_model_create` check the rest.
/// A parameter whose field lies beyond the caller's `struct_size` (a program built against
/// an earlier version) is refused with `DBTD_STATUS_WRONG_STRUCT_SIZE` unless the value is
/// the one such a struct reads as. On error `*params` is unchanged.
///
/// # Safety
/// `params` points to a readable and writable `dbtd_params` whose `struct_size` is set;
/// `name` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_params_set(
    params: *mut dbtd_params,
    name: *const c_char,
    value: f64,
) -> dbtd_status {
    guard("dbtd_params_set", || {
        let name = try_str!(name);
        // SAFETY: forwarded from the caller.
        let mut p = unsafe { dbtd_params::read(params, "params") }?;
        p.set(name, value)?;
        // SAFETY: forwarded from the caller.
        unsafe { write_params(params, "params", &p) }?;
        // A caller built before the field was appended has no room for it: the write left
        // its struct as it was, and the value must not be dropped silently.
        // SAFETY: forwarded from the caller.
        let back = unsafe { dbtd_params::read(params, "params") }?;
        if back.get(name)?.to_bits() != p.get(name)?.to_bits() {
            // SAFETY: non-null (the reads above succeeded) and its first field, the size,
            // is readable (the caller's promise); read unaligned as the boundary does.
            let size = unsafe { params.cast::<usize>().read_unaligned() };
            return Err(Failure::new(
                dbtd_status::WrongStructSize,
                format!(
                    "params: a dbtd_params of struct_size {} has no field {name} (it was appended in a later version; build against this header to set it)",
                    size
                ),
            ));
        }
        Ok(())
    })
}

/// Reads the parameter called `name` into `*value` (integers and switches as whole
/// numbers).
///
/// # Safety
/// `params` points to a readable `dbtd_params` whose `struct_size` is set; `name` is a
/// NUL-terminated string; `value` points to a writable `double`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_params_get(
    params: *const dbtd_params,
    name: *const c_char,
    value: *mut f64,
) -> dbtd_status {
    guard("dbtd_params_get", || {
        let name = try_str!(name);
        let value = try_out!(value);
        // SAFETY: forwarded from the caller.
        let p = unsafe { dbtd_params::read(params, "params") }?;
        let v = p.get(name)?;
        // SAFETY: checked non-null; the caller promises it is writable.
        unsafe { value.write(v) };
        Ok(())
    })
}

/// What the library knows of one parameter (`dbtd_param_info_at`).
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct dbtd_param_info {
    /// `sizeof(dbtd_param_info)` as the caller compiled it.
    pub struct_size: usize,
    /// Position in the table (and in `dbtd_params` after `struct_size`).
    pub index: usize,
    /// Name, as accepted by `dbtd_params_set`; static, never freed.
    pub name: *const c_char,
    /// SI unit ("1" for dimensionless); static.
    pub unit: *const c_char,
    /// One line for people; static.
    pub description: *const c_char,
    /// A `dbtd_param_kind` value.
    pub kind: u32,
}

// SAFETY: repr(C), first field usize struct_size; raw pointers and integers are valid for
// every bit pattern (the library only writes this struct, never reads caller pointers).
unsafe impl SizedStruct for dbtd_param_info {
    const MIN_SIZE: usize = std::mem::size_of::<dbtd_param_info>();
    const NAME: &'static str = "dbtd_param_info";
    fn set_size(&mut self, size: usize) {
        self.struct_size = size;
    }
}

/// NUL-terminated copies of the table's texts, made once.
fn table_texts() -> &'static [[CString; 3]] {
    static TEXTS: OnceLock<Vec<[CString; 3]>> = OnceLock::new();
    TEXTS.get_or_init(|| {
        let c = |s: &str| CString::new(s).expect("table texts have no NUL");
        PARAMETERS
            .iter()
            .map(|p| [c(p.name), c(p.unit), c(p.description)])
            .collect()
    })
}

/// Writes the number of parameters in the table to `*count`.
///
/// # Safety
/// `count` points to a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_param_count(count: *mut usize) -> dbtd_status {
    guard("dbtd_param_count", || {
        let count = try_out!(count);
        // SAFETY: checked non-null; the caller promises it is writable.
        unsafe { count.write(PARAMETERS.len()) };
        Ok(())
    })
}

/// Describes parameter number `index` (0 .. count-1) in `*info`; the strings it points to
/// are static. `DBTD_STATUS_INVALID_ARGUMENT` if `index` is out of range.
///
/// # Safety
/// `info` points to a writable `dbtd_param_info` whose `struct_size` is set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_param_info_at(
    index: usize,
    info: *mut dbtd_param_info,
) -> dbtd_status {
    guard("dbtd_param_info_at", || {
        let Some(p) = PARAMETERS.get(index) else {
            return Err(Failure::new(
                dbtd_status::InvalidArgument,
                format!(
                    "parameter index {index} is out of range (0..{})",
                    PARAMETERS.len()
                ),
            ));
        };
        let texts = &table_texts()[index];
        let value = dbtd_param_info {
            struct_size: 0,
            index,
            name: texts[0].as_ptr(),
            unit: texts[1].as_ptr(),
            description: texts[2].as_ptr(),
            kind: match p.kind {
                ParamKind::Real => dbtd_param_kind::Real as u32,
                ParamKind::Integer => dbtd_param_kind::Integer as u32,
                ParamKind::Boolean => dbtd_param_kind::Boolean as u32,
            },
        };
        // SAFETY: forwarded from the caller.
        unsafe { write_sized(info, "info", value) }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_table_name_reaches_its_own_field() {
        let base = Params::default();
        for (i, info) in PARAMETERS.iter().enumerate() {
            let mut c = dbtd_params::from_core(&base);
            let old = (info.get)(&base);
            let new = match info.kind {
                ParamKind::Real => old * 1.5 + 1.0 + i as f64,
                ParamKind::Integer if matches!(info.name, "model" | "start" | "axial_drive") => {
                    1.0 - old
                }
                ParamKind::Integer => old + 2.0 + i as f64,
                ParamKind::Boolean => 1.0 - old,
            };
            let name = CString::new(info.name).unwrap();
            // SAFETY: valid pointers to locals.
            let s = unsafe { dbtd_params_set(&mut c, name.as_ptr(), new) };
            assert_eq!(s, dbtd_status::Ok, "{}", info.name);
            let p = c.to_core().unwrap();
            for (k, other) in PARAMETERS.iter().enumerate() {
                let want = if k == i { new } else { (other.get)(&base) };
                assert_eq!(
                    (other.get)(&p),
                    want,
                    "setting {} changed {}",
                    info.name,
                    other.name
                );
            }
            let mut got = f64::NAN;
            // SAFETY: valid pointers to locals.
            assert_eq!(
                unsafe { dbtd_params_get(&c, name.as_ptr(), &mut got) },
                dbtd_status::Ok
            );
            assert_eq!(got, new);
        }
    }

    #[test]
    fn conversion_round_trips() {
        let p = Params {
            model: ModelKind::Rgd,
            start: StartMode::Rest,
            lateral_cutting: false,
            axial_drive: AxialDrive::Wob,
            omega_kick: -0.25,
            lateral_stick: true,
            ..Params::default()
        };
        assert_eq!(dbtd_params::from_core(&p).to_core().unwrap(), p);
        let mut c = dbtd_params::from_core(&p);
        c.lateral_cutting = 2;
        assert_eq!(
            c.to_core().unwrap_err().status,
            dbtd_status::ParamNotInteger
        );
        c.lateral_cutting = 0;
        c.model = 5;
        assert_eq!(
            c.to_core().unwrap_err().status,
            dbtd_status::ParamOutOfRange
        );
    }
}
