//! C interface of hsmc: the flight-loop API (`FlightController`, run in f64
//! or f32 inside, doubles at the boundary) and the simulator's plant for
//! software-in-the-loop tests. The header `include/hsmc.h` is generated
//! from this file by cbindgen (build.rs; a test keeps the checked-in copy
//! current).
//!
//! Every function returns [`HSMC_OK`] or an error code, with a one-line
//! message from [`hsmc_last_error`] (per thread). No panic crosses the
//! boundary: each body runs under `catch_unwind`. Null pointers are
//! refused with [`HSMC_INVALID_ARGUMENT`].

use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight::{Command, Counters, FlightController, Measurement};
use hsmc_core::reference::{RefSample, Reference, Scenario};
use hsmc_core::State;
use hsmc_sim::config::presets::Preset;
use hsmc_sim::config::Config;
use std::cell::RefCell;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

mod imu;
mod plant;
mod step;
pub use imu::*;
pub use plant::*;
pub use step::*;

// The flight loop for firmware (`hsmc_fc32_*`, no std, in the caller's
// memory) and the codes every function returns.
pub use hsmc_chip::c_api::*;

/// Arithmetic of the flight controller.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HsmcPrecision {
    F64 = 0,
    F32 = 1,
}

/// Reference position `[x, y, z, psi]` and its first three derivatives.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct HsmcReference {
    pub pos: [f64; 4],
    pub vel: [f64; 4],
    pub acc: [f64; 4],
    pub jerk: [f64; 4],
}

/// One step's command.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct HsmcCommand {
    /// Total thrust after the limits (N).
    pub fz: f64,
    /// Body torques C1, C2, C3 (N·m).
    pub torque: [f64; 3],
    /// Rotor speeds through the inverse mixer (rad/s).
    pub rotor_speed: [f64; 4],
    /// Thrust clamped or a rotor speed outside its limits.
    pub saturated: bool,
    /// Part of the measurement was not fused (non-finite, gated, refused).
    pub measurement_rejected: bool,
}

/// What the flight controller refused or repaired since it was made or reset.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct HsmcCounters {
    pub steps: u64,
    pub skipped_channels: u64,
    pub gate_rejections: u64,
    pub filter_errors: u64,
    pub estimate_restored: u64,
    pub invalid_dt: u64,
    pub invalid_reference: u64,
    pub invalid_commands: u64,
}

// Boxed already (the handle): the size difference does not matter.
#[allow(clippy::large_enum_variant)]
enum Inner {
    F64(FlightController<f64>),
    F32(FlightController<f32>),
}

/// A flight controller (opaque).
pub struct HsmcFlightController {
    inner: Inner,
}

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

struct Error(i32, String);

fn invalid(msg: impl Into<String>) -> Error {
    Error(HSMC_INVALID_ARGUMENT, msg.into())
}

/// Runs `f`, turning errors and panics into a code and the last error.
fn guard(f: impl FnOnce() -> Result<(), Error>) -> i32 {
    let result = catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| {
        let what = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(Error(
            HSMC_INTERNAL_ERROR,
            format!("internal error: {what}"),
        ))
    });
    match result {
        Ok(()) => HSMC_OK,
        Err(Error(code, msg)) => {
            LAST_ERROR.with(|e| *e.borrow_mut() = msg);
            code
        }
    }
}

fn text<'a>(p: *const c_char, what: &str) -> Result<Option<&'a str>, Error> {
    if p.is_null() {
        return Ok(None);
    }
    // SAFETY: the caller passes a NUL-terminated string (documented).
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str()
        .map(Some)
        .map_err(|_| invalid(format!("{what}: not UTF-8")))
}

fn config(toml: *const c_char) -> Result<Config, Error> {
    let base = Preset::Default.config();
    match text(toml, "config")? {
        None => Ok(base),
        Some(t) => base
            .overlay_toml(t, "config")
            .map_err(|e| Error(HSMC_INVALID_CONFIG, e.to_string())),
    }
}

/// The controller named `controller` and the configuration of
/// `config_toml` resolved for it.
fn controller_config(
    controller: *const c_char,
    config_toml: *const c_char,
) -> Result<(ControllerKind, Config), Error> {
    let name =
        text(controller, "controller")?.ok_or_else(|| invalid("controller: null pointer"))?;
    let kind = ControllerKind::from_name(name).ok_or_else(|| {
        invalid(format!(
            "controller: unknown '{name}' (one of {})",
            ControllerKind::NAMES.join(", ")
        ))
    })?;
    let cfg = config(config_toml)?
        .resolve(kind, "custom")
        .map_err(|e| Error(HSMC_INVALID_CONFIG, e.to_string()))?;
    Ok((kind, cfg))
}

fn reference(r: &HsmcReference) -> RefSample {
    RefSample {
        pos: r.pos,
        vel: r.vel,
        acc: r.acc,
        jerk: r.jerk,
    }
}

fn command<T: hsmc_core::Real>(c: &Command<T>) -> HsmcCommand {
    HsmcCommand {
        fz: c.fz.to_f64(),
        torque: c.torque.map(T::to_f64),
        rotor_speed: c.rotor_speed.map(T::to_f64),
        saturated: c.saturated,
        measurement_rejected: c.measurement_rejected,
    }
}

fn counters(c: &Counters) -> HsmcCounters {
    HsmcCounters {
        steps: c.steps,
        skipped_channels: c.skipped_channels,
        gate_rejections: c.gate_rejections,
        filter_errors: c.filter_errors,
        estimate_restored: c.estimate_restored,
        invalid_dt: c.invalid_dt,
        invalid_reference: c.invalid_reference,
        invalid_commands: c.invalid_commands,
    }
}

/// Borrows `p` mutably, or an error naming `what`.
fn get<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Error> {
    // SAFETY: a non-null pointer is one this library handed out (documented).
    unsafe { p.as_mut() }.ok_or_else(|| invalid(format!("{what}: null pointer")))
}

fn get_ref<'a, T>(p: *const T, what: &str) -> Result<&'a T, Error> {
    // SAFETY: as `get`.
    unsafe { p.as_ref() }.ok_or_else(|| invalid(format!("{what}: null pointer")))
}

fn array<'a, const N: usize>(p: *const f64, what: &str) -> Result<&'a [f64; N], Error> {
    // SAFETY: the caller passes N readable doubles (documented per function).
    unsafe { p.cast::<[f64; N]>().as_ref() }.ok_or_else(|| invalid(format!("{what}: null pointer")))
}

fn array_mut<'a, const N: usize>(p: *mut f64, what: &str) -> Result<&'a mut [f64; N], Error> {
    // SAFETY: the caller passes N writable doubles (documented per function).
    unsafe { p.cast::<[f64; N]>().as_mut() }.ok_or_else(|| invalid(format!("{what}: null pointer")))
}

/// Copies `text` into `buf` (at most `len` bytes with the terminating NUL)
/// and returns its full length.
///
/// # Safety
/// `buf` is null or points to `len` writable bytes.
unsafe fn copy_out(text: &str, buf: *mut c_char, len: usize) -> usize {
    if !buf.is_null() && len > 0 {
        let n = text.len().min(len - 1);
        // SAFETY: `buf` has `len` bytes; n + 1 <= len.
        unsafe {
            std::ptr::copy_nonoverlapping(text.as_ptr(), buf.cast::<u8>(), n);
            *buf.add(n) = 0;
        }
    }
    text.len()
}

/// Copies the calling thread's last error message into `buf` (at most
/// `len` bytes with the terminating NUL) and returns its full length.
///
/// # Safety
/// `buf` is null or points to `len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn hsmc_last_error(buf: *mut c_char, len: usize) -> usize {
    // SAFETY: as this function's contract.
    LAST_ERROR.with(|e| unsafe { copy_out(&e.borrow(), buf, len) })
}

/// Copies `names[index]` into `buf` ([`copy_out`]) and returns its length;
/// 0 past the end: what each table's name function gives C.
///
/// # Safety
/// As [`copy_out`].
unsafe fn copy_name(names: &[&str], index: usize, buf: *mut c_char, len: usize) -> usize {
    match names.get(index) {
        // SAFETY: as this function's contract.
        Some(name) => unsafe { copy_out(name, buf, len) },
        None => 0,
    }
}

/// Copies the name of the controller table's entry `index` (from 0, in
/// the table's order) into `buf` as `hsmc_last_error` does and returns its
/// length; 0 past the table's end. A program that flies every controller
/// counts up from 0 until it gets 0.
///
/// # Safety
/// `buf` is null or points to `len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn hsmc_controller_name(index: usize, buf: *mut c_char, len: usize) -> usize {
    // SAFETY: as this function's contract.
    unsafe { copy_name(&ControllerKind::NAMES, index, buf, len) }
}

/// Whether the default lists (a comparison, the fault suite) fly the
/// controller named `controller` on the paper's vehicle: 1 yes, 0 no (the
/// firmware and PX4 controllers, made for real airframes, fly there only
/// when named), -1 for a NULL or unknown name.
///
/// # Safety
/// `controller` is NULL or NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn hsmc_controller_on_paper_vehicle(controller: *const c_char) -> i32 {
    match text(controller, "controller")
        .ok()
        .flatten()
        .and_then(ControllerKind::from_name)
    {
        Some(k) => i32::from(k.on_paper_vehicle()),
        None => -1,
    }
}

/// Copies the name of the sensor table's suite `index` (from 0: "paper",
/// then the IMU EKF's suites, for `[sensors] suite`) into `buf` as
/// `hsmc_controller_name` does and returns its length; 0 past the end.
///
/// # Safety
/// `buf` is null or points to `len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn hsmc_sensor_suite_name(
    index: usize,
    buf: *mut c_char,
    len: usize,
) -> usize {
    // SAFETY: as this function's contract.
    unsafe { copy_name(&hsmc_sim::config::SensorSuite::NAMES, index, buf, len) }
}

/// Copies the name of the airframe table's entry `index` (from 0: "paper",
/// then the real airframes, for `[vehicle] airframe`) into `buf` as
/// `hsmc_controller_name` does and returns its length; 0 past the end.
///
/// # Safety
/// `buf` is null or points to `len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn hsmc_airframe_name(index: usize, buf: *mut c_char, len: usize) -> usize {
    // SAFETY: as this function's contract.
    unsafe { copy_name(&hsmc_core::rigid_body::airframes::NAMES, index, buf, len) }
}

/// Makes a flight controller for `controller` ("ahsmc", "ihsmc", "chsmc",
/// "pid", "sosmc", "se3", "mellinger", "cf-pid", "indi", "px4";
/// `hsmc_controller_name` lists them) from the default
/// preset with the TOML text `config` merged over it (NULL for none), in
/// `precision`, into `*out`.
///
/// # Safety
/// `controller` and `config` are NULL or NUL-terminated; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn hsmc_fc_new(
    controller: *const c_char,
    config_toml: *const c_char,
    precision: i32,
    out: *mut *mut HsmcFlightController,
) -> i32 {
    guard(|| {
        let out = get(out, "out")?;
        let (kind, cfg) = controller_config(controller, config_toml)?;
        let fc = cfg
            .flight_config(kind)
            .map_err(|e| Error(HSMC_INVALID_CONFIG, e.to_string()))?;
        let bad = |e: hsmc_core::flight::FlightError| Error(HSMC_INVALID_CONFIG, e.to_string());
        // An integer, not the enum: a value outside it is refused, not
        // undefined behaviour.
        let inner = match precision {
            p if p == HsmcPrecision::F64 as i32 => {
                Inner::F64(FlightController::new(&fc).map_err(bad)?)
            }
            p if p == HsmcPrecision::F32 as i32 => {
                Inner::F32(FlightController::new(&fc).map_err(bad)?)
            }
            p => {
                return Err(invalid(format!(
                    "precision: {p} is not HsmcPrecision_F64 (0) or HsmcPrecision_F32 (1)"
                )))
            }
        };
        *out = Box::into_raw(Box::new(HsmcFlightController { inner }));
        Ok(())
    })
}

/// One control period: `y` holds 12 measured values (state order x, y, z,
/// phi, theta, psi, then the rates; the pose-only model reads the first
/// six), `channels` which arrived (bit i for component i; 0xFFF all), `r`
/// the reference, `dt` the time since the last step (s). Writes `*out`.
///
/// # Safety
/// `fc` from [`hsmc_fc_new`]; `y` points to 12 doubles; `r`, `out` valid.
#[no_mangle]
pub unsafe extern "C" fn hsmc_fc_step(
    fc: *mut HsmcFlightController,
    y: *const f64,
    channels: u16,
    r: *const HsmcReference,
    dt: f64,
    out: *mut HsmcCommand,
) -> i32 {
    guard(|| {
        let fc = get(fc, "fc")?;
        let y = State::from(*array::<12>(y, "y")?);
        let r = reference(get_ref(r, "r")?);
        let out = get(out, "out")?;
        *out = match &mut fc.inner {
            Inner::F64(c) => command(&c.step(
                &Measurement {
                    values: y,
                    channels,
                },
                &r,
                dt,
            )),
            Inner::F32(c) => {
                let m = Measurement {
                    values: y.map(|v| v as f32),
                    channels,
                };
                command(&c.step(&m, &r.cast(), dt as f32))
            }
        };
        Ok(())
    })
}

/// Back to the initial estimate and controller state; counters cleared.
///
/// # Safety
/// `fc` from [`hsmc_fc_new`].
#[no_mangle]
pub unsafe extern "C" fn hsmc_fc_reset(fc: *mut HsmcFlightController) -> i32 {
    guard(|| {
        match &mut get(fc, "fc")?.inner {
            Inner::F64(c) => c.reset(),
            Inner::F32(c) => c.reset(),
        }
        Ok(())
    })
}

/// The current estimate (12 doubles, state order) into `out`.
///
/// # Safety
/// `fc` from [`hsmc_fc_new`]; `out` points to 12 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn hsmc_fc_estimate(fc: *const HsmcFlightController, out: *mut f64) -> i32 {
    guard(|| {
        let fc = get_ref(fc, "fc")?;
        let out = array_mut::<12>(out, "out")?;
        *out = match &fc.inner {
            Inner::F64(c) => (*c.estimate()).into(),
            Inner::F32(c) => c.estimate().map(f64::from).into(),
        };
        Ok(())
    })
}

/// The counters of refused or repaired inputs into `*out`.
///
/// # Safety
/// `fc` from [`hsmc_fc_new`]; `out` valid.
#[no_mangle]
pub unsafe extern "C" fn hsmc_fc_counters(
    fc: *const HsmcFlightController,
    out: *mut HsmcCounters,
) -> i32 {
    guard(|| {
        let fc = get_ref(fc, "fc")?;
        *get(out, "out")? = match &fc.inner {
            Inner::F64(c) => counters(c.counters()),
            Inner::F32(c) => counters(c.counters()),
        };
        Ok(())
    })
}

/// Frees a flight controller (NULL is ignored).
///
/// # Safety
/// `fc` from [`hsmc_fc_new`], not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn hsmc_fc_free(fc: *mut HsmcFlightController) {
    if !fc.is_null() {
        // SAFETY: made by Box::into_raw in hsmc_fc_new.
        drop(unsafe { Box::from_raw(fc) });
    }
}

/// The reference of the paper's scenario ("setpoint", "trajectory",
/// "square" or 1, 2, 3) at time `t` into `*out`.
///
/// # Safety
/// `scenario` NUL-terminated; `out` valid.
#[no_mangle]
pub unsafe extern "C" fn hsmc_scenario_reference(
    scenario: *const c_char,
    t: f64,
    out: *mut HsmcReference,
) -> i32 {
    guard(|| {
        let name = text(scenario, "scenario")?.ok_or_else(|| invalid("scenario: null pointer"))?;
        let s = Scenario::from_name(name).ok_or_else(|| {
            invalid(format!(
                "scenario: unknown '{name}' (setpoint, trajectory, square)"
            ))
        })?;
        if !t.is_finite() {
            return Err(invalid(format!("t: must be finite (got {t})")));
        }
        let r = s.sample(t);
        *get(out, "out")? = HsmcReference {
            pos: r.pos,
            vel: r.vel,
            acc: r.acc,
            jerk: r.jerk,
        };
        Ok(())
    })
}
