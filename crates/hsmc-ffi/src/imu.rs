//! The flight loop on an IMU behind the C interface: IMU samples and
//! aiding measurements in as they arrive, a command per control period.

use super::{
    array, array_mut, command, controller_config, get, get_ref, guard, invalid, reference,
};
use super::{counters, Error, HsmcCommand, HsmcCounters, HsmcReference, HSMC_INVALID_CONFIG};
use hsmc_core::flight_imu::ImuFlightController;
use hsmc_core::ins::{Aid, Aiding, ImuSample, Nav, Refusal};
use hsmc_core::State;
use hsmc_sim::config::EstimatorKind;
use std::ffi::c_char;

/// A sample or measurement was refused, and counted in [`HsmcInsStats`]:
/// not finite; an IMU sample beyond the configured full scale
/// (`sensors.imu.gyro_range`, `accel_range`), not later than the previous,
/// less than half an IMU period after it or more than 4 periods (after a
/// refused late sample, the next one a period later is taken: a resync);
/// a measurement older than the estimator's horizon, its buffer full,
/// more than 1 s after the newest IMU sample, or one no sensor gives: a
/// σ ≤ 0, an attitude quaternion whose norm is more than 0.01 from 1, a
/// magnetometer reading weaker than 1e-6 (in its unit) or within 3° of
/// vertical at the current attitude. The estimate stays finite.
pub const HSMC_REFUSED: i32 = 4;

/// The kinds of aiding measurement of [`hsmc_imu_fc_push_aiding`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HsmcAidKind {
    /// World position (3 values, m), σ per axis (3).
    Position = 0,
    /// World velocity (3 values, m/s), σ per axis (3).
    Velocity = 1,
    /// Attitude quaternion w, x, y, z body to world (4 values), σ (1, rad).
    Attitude = 2,
    /// Height (1 value, m), σ (1).
    Height = 3,
    /// Magnetic field in the body frame (3 values), heading σ (1, rad).
    Magnetometer = 4,
}

/// What the IMU estimator has done (per kind: position, velocity,
/// attitude, height, heading, constant-position pseudo-measurement).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct HsmcInsStats {
    pub imu_samples: u64,
    pub imu_refused: u64,
    pub fused: [u64; 6],
    pub rejected: [u64; 6],
    pub late: u64,
    pub refused: u64,
    /// IMU samples beyond the full scale, and too soon or too late.
    pub imu_out_of_range: u64,
    pub imu_timing: u64,
    /// Gaps in the IMU samples the estimate went on after.
    pub imu_resyncs: u64,
    /// Measurements no sensor gives, per kind (as `fused`).
    pub implausible: [u64; 6],
}

/// A flight controller on the IMU EKF (opaque).
pub struct HsmcImuFlightController(ImuFlightController);

fn refusal(r: Result<(), Refusal>) -> Result<(), Error> {
    r.map_err(|e| Error(HSMC_REFUSED, format!("refused: {e:?}")))
}

/// A flight controller running `controller` on the IMU EKF of the
/// configuration (the default preset with `config_toml` merged over it;
/// it needs `[estimator] kind = "imu"`, its sensors and estimator
/// settings), starting at `initial.estimate` at time 0, into `*out`.
///
/// # Safety
/// `controller` NUL-terminated; `config_toml` NULL or NUL-terminated;
/// `out` writable.
#[no_mangle]
pub unsafe extern "C" fn hsmc_imu_fc_new(
    controller: *const c_char,
    config_toml: *const c_char,
    out: *mut *mut HsmcImuFlightController,
) -> i32 {
    guard(|| {
        let out = get(out, "out")?;
        let (kind, cfg) = controller_config(controller, config_toml)?;
        if cfg.estimator.kind != EstimatorKind::Imu {
            return Err(Error(
                HSMC_INVALID_CONFIG,
                "estimator.kind: must be \"imu\" for an IMU flight controller".into(),
            ));
        }
        let bad = |e: String| Error(HSMC_INVALID_CONFIG, e);
        let fc = cfg.flight_config(kind).map_err(|e| bad(e.to_string()))?;
        let ins = hsmc_sim::sim::onboard::ins_config(&cfg);
        let nav = Nav::from_euler(&State::from(cfg.initial.estimate));
        let c = ImuFlightController::new(&fc, ins, nav, 0.0).map_err(|e| bad(e.to_string()))?;
        *out = Box::into_raw(Box::new(HsmcImuFlightController(c)));
        Ok(())
    })
}

/// An IMU sample: the interval ending at `t` (s), its mean body rate
/// `gyro` (3, rad/s) and specific force `accel` (3, m/s²).
///
/// # Safety
/// `fc` from [`hsmc_imu_fc_new`]; `gyro` and `accel` point to 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn hsmc_imu_fc_push_imu(
    fc: *mut HsmcImuFlightController,
    t: f64,
    gyro: *const f64,
    accel: *const f64,
) -> i32 {
    hsmc_imu_fc_push_imu_clipped(fc, t, gyro, accel, 0)
}

/// [`hsmc_imu_fc_push_imu`] with the accelerometer's clipping flags:
/// bit i of `clipping` set if axis i (x, y, z) reached its full scale in
/// the interval (PX4's `sensor_combined.accelerometer_clipping`).
///
/// # Safety
/// As [`hsmc_imu_fc_push_imu`].
#[no_mangle]
pub unsafe extern "C" fn hsmc_imu_fc_push_imu_clipped(
    fc: *mut HsmcImuFlightController,
    t: f64,
    gyro: *const f64,
    accel: *const f64,
    clipping: u8,
) -> i32 {
    guard(|| {
        let fc = get(fc, "fc")?;
        let s = ImuSample {
            t,
            gyro: *array::<3>(gyro, "gyro")?,
            accel: *array::<3>(accel, "accel")?,
            clipped: core::array::from_fn(|i| clipping & (1 << i) != 0),
        };
        refusal(fc.0.push_imu(&s))
    })
}

/// An aiding measurement of `kind` taken at `t` (s): `values` and `sigma`
/// as [`HsmcAidKind`] lists them.
///
/// # Safety
/// `fc` from [`hsmc_imu_fc_new`]; `values` and `sigma` point to as many
/// doubles as `kind` takes.
#[no_mangle]
pub unsafe extern "C" fn hsmc_imu_fc_push_aiding(
    fc: *mut HsmcImuFlightController,
    kind: i32,
    t: f64,
    values: *const f64,
    sigma: *const f64,
) -> i32 {
    guard(|| {
        let fc = get(fc, "fc")?;
        let one = |p| array::<1>(p, "sigma").map(|s| s[0]);
        let aid = match kind {
            k if k == HsmcAidKind::Position as i32 => Aid::Position {
                p: *array::<3>(values, "values")?,
                sigma: *array::<3>(sigma, "sigma")?,
            },
            k if k == HsmcAidKind::Velocity as i32 => Aid::Velocity {
                v: *array::<3>(values, "values")?,
                sigma: *array::<3>(sigma, "sigma")?,
            },
            k if k == HsmcAidKind::Attitude as i32 => Aid::Attitude {
                q: *array::<4>(values, "values")?,
                sigma: one(sigma)?,
            },
            k if k == HsmcAidKind::Height as i32 => Aid::Height {
                z: array::<1>(values, "values")?[0],
                sigma: one(sigma)?,
            },
            k if k == HsmcAidKind::Magnetometer as i32 => Aid::Magnetometer {
                m: *array::<3>(values, "values")?,
                sigma: one(sigma)?,
            },
            k => return Err(invalid(format!("kind: unknown {k} (0..=4)"))),
        };
        refusal(fc.0.push_aiding(&Aiding { t, aid }))
    })
}

/// One control period on the current estimate toward `r`: the command into
/// `*out`.
///
/// # Safety
/// `fc` from [`hsmc_imu_fc_new`]; `r` and `out` valid.
#[no_mangle]
pub unsafe extern "C" fn hsmc_imu_fc_control(
    fc: *mut HsmcImuFlightController,
    r: *const HsmcReference,
    out: *mut HsmcCommand,
) -> i32 {
    guard(|| {
        let fc = get(fc, "fc")?;
        let r = reference(get_ref(r, "r")?);
        *get(out, "out")? = command(&fc.0.control(&r));
        Ok(())
    })
}

/// The estimate (12 doubles, the controllers' Euler state) into `out`.
///
/// # Safety
/// `fc` from [`hsmc_imu_fc_new`]; `out` points to 12 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn hsmc_imu_fc_estimate(
    fc: *const HsmcImuFlightController,
    out: *mut f64,
) -> i32 {
    guard(|| {
        let fc = get_ref(fc, "fc")?;
        array_mut::<12>(out, "out")?.copy_from_slice(fc.0.estimate().as_slice());
        Ok(())
    })
}

/// The estimator's counts into `*out`.
///
/// # Safety
/// `fc` from [`hsmc_imu_fc_new`]; `out` valid.
#[no_mangle]
pub unsafe extern "C" fn hsmc_imu_fc_stats(
    fc: *const HsmcImuFlightController,
    out: *mut HsmcInsStats,
) -> i32 {
    guard(|| {
        let s = get_ref(fc, "fc")?.0.stats();
        *get(out, "out")? = HsmcInsStats {
            imu_samples: s.imu_samples,
            imu_refused: s.imu_refused,
            fused: s.fused,
            rejected: s.rejected,
            late: s.late,
            refused: s.refused,
            imu_out_of_range: s.imu_out_of_range,
            imu_timing: s.imu_timing,
            imu_resyncs: s.imu_resyncs,
            implausible: s.implausible,
        };
        Ok(())
    })
}

/// The flight loop's counters into `*out`: `steps`, `invalid_reference`
/// and `invalid_commands` (the estimator's own counts are in
/// [`hsmc_imu_fc_stats`]; the paper filter's counters stay 0 here).
///
/// # Safety
/// `fc` from [`hsmc_imu_fc_new`]; `out` valid.
#[no_mangle]
pub unsafe extern "C" fn hsmc_imu_fc_counters(
    fc: *const HsmcImuFlightController,
    out: *mut HsmcCounters,
) -> i32 {
    guard(|| {
        *get(out, "out")? = counters(get_ref(fc, "fc")?.0.counters());
        Ok(())
    })
}

/// Frees an IMU flight controller (NULL is ignored).
///
/// # Safety
/// `fc` from [`hsmc_imu_fc_new`], not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn hsmc_imu_fc_free(fc: *mut HsmcImuFlightController) {
    if !fc.is_null() {
        // SAFETY: made by Box::into_raw in hsmc_imu_fc_new.
        drop(unsafe { Box::from_raw(fc) });
    }
}
