//! One controller of the table on the rigid body's true state, one control
//! period per call (`hsmc_sim::controller`), for checking it against a
//! firmware's implementation or flying it in a loop of one's own.

use super::{array, controller_config, get, get_ref, guard, invalid, Error, HSMC_REFUSED};
use hsmc_sim::controller::{StepController, StepError, StepReference, STATE_LEN};
use std::ffi::c_char;

/// A controller alone (opaque): no estimator, no actuator limits.
pub struct HsmcController(StepController);

/// What the controller tracks this period (world frame, z up).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct HsmcStepReference {
    /// Position (m), velocity (m/s), acceleration (m/s²).
    pub pos: [f64; 3],
    pub vel: [f64; 3],
    pub acc: [f64; 3],
    /// Yaw (rad) and yaw rate (rad/s).
    pub yaw: f64,
    pub yaw_rate: f64,
}

/// What it commands, before any actuator limit.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct HsmcWrench {
    /// Collective thrust along body z (N).
    pub thrust: f64,
    /// Body moments Mx, My, Mz (N·m, FLU).
    pub torque: [f64; 3],
}

/// Makes the controller `controller` (a name `hsmc_controller_name` lists)
/// with the gains and nominal vehicle of the default preset with
/// `config_toml` merged over it (NULL for none; `[vehicle] airframe` picks
/// an airframe and its gains, `[simulation] ts` the period between calls),
/// into `*out`.
///
/// # Safety
/// `controller` and `config_toml` are NULL or NUL-terminated; `out` writable.
#[no_mangle]
pub unsafe extern "C" fn hsmc_controller_new(
    controller: *const c_char,
    config_toml: *const c_char,
    out: *mut *mut HsmcController,
) -> i32 {
    guard(|| {
        let out = get(out, "out")?;
        let (kind, cfg) = controller_config(controller, config_toml)?;
        *out = Box::into_raw(Box::new(HsmcController(StepController::new(&cfg, kind))));
        Ok(())
    })
}

/// One control period at time `t` (s): `state` holds the rigid body's 13
/// values `[x, y, z, vx, vy, vz, qw, qx, qy, qz, p, q, r]` (world z up,
/// body FLU, scalar-first unit quaternion, body rates). Writes `*out`.
/// A non-finite value, a quaternion whose norm is more than 1e-6 from 1
/// or a `t` before the last call's is refused with
/// `HSMC_INVALID_ARGUMENT`; a command that is not finite with
/// `HSMC_REFUSED` (the controller's state is kept as before the call).
///
/// # Safety
/// `c` from [`hsmc_controller_new`]; `state` points to 13 doubles; `r`,
/// `out` valid.
#[no_mangle]
pub unsafe extern "C" fn hsmc_controller_control(
    c: *mut HsmcController,
    t: f64,
    state: *const f64,
    r: *const HsmcStepReference,
    out: *mut HsmcWrench,
) -> i32 {
    guard(|| {
        let c = get(c, "controller")?;
        let state = array::<STATE_LEN>(state, "state")?;
        let r = get_ref(r, "r")?;
        let out = get(out, "out")?;
        let r = StepReference {
            pos: r.pos,
            vel: r.vel,
            acc: r.acc,
            yaw: r.yaw,
            yaw_rate: r.yaw_rate,
        };
        let w = c.0.control(t, state, &r).map_err(|e| match e {
            StepError::Diverged => Error(HSMC_REFUSED, e.to_string()),
            e => invalid(e.to_string()),
        })?;
        *out = HsmcWrench {
            thrust: w.thrust,
            torque: w.torque,
        };
        Ok(())
    })
}

/// Forgets the integrators and the previous step.
///
/// # Safety
/// `c` from [`hsmc_controller_new`].
#[no_mangle]
pub unsafe extern "C" fn hsmc_controller_reset(c: *mut HsmcController) -> i32 {
    guard(|| {
        get(c, "controller")?.0.reset();
        Ok(())
    })
}

/// Frees a controller (NULL is ignored).
///
/// # Safety
/// `c` from [`hsmc_controller_new`], not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn hsmc_controller_free(c: *mut HsmcController) {
    if !c.is_null() {
        // SAFETY: made by Box::into_raw in hsmc_controller_new.
        drop(unsafe { Box::from_raw(c) });
    }
}
