//! The simulator's plant behind the C interface, for software-in-the-loop
//! tests of the flight controller.

use super::{array_mut, config, get, get_ref, guard, invalid, HsmcCommand};
use hsmc_core::Input;
use hsmc_sim::plant::SilPlant;
use std::ffi::c_char;

/// The simulator's plant with its seeded noise (opaque).
pub struct HsmcPlant(SilPlant);

/// The simulator's plant (the default preset with `config_toml` merged over
/// it, NULL for none) at its initial state, with the measurement noise and
/// disturbances of `seed`, into `*out`.
///
/// # Safety
/// `config_toml` NULL or NUL-terminated; `out` writable.
#[no_mangle]
pub unsafe extern "C" fn hsmc_plant_new(
    config_toml: *const c_char,
    seed: u64,
    out: *mut *mut HsmcPlant,
) -> i32 {
    guard(|| {
        let out = get(out, "out")?;
        let plant = SilPlant::new(config(config_toml)?, seed);
        *out = Box::into_raw(Box::new(HsmcPlant(plant)));
        Ok(())
    })
}

/// A noisy measurement of the plant's state (12 doubles) into `y`.
///
/// # Safety
/// `plant` from [`hsmc_plant_new`]; `y` points to 12 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn hsmc_plant_measure(plant: *mut HsmcPlant, y: *mut f64) -> i32 {
    guard(|| {
        let p = get(plant, "plant")?;
        let y = array_mut::<12>(y, "y")?;
        *y = p.0.measure().into();
        Ok(())
    })
}

/// Integrates one control period (the configuration's `ts`, RK4 sub-steps)
/// with the thrust and torques of `cmd` held; a non-finite command, or one
/// that makes the state non-finite, is refused and the state kept.
///
/// # Safety
/// `plant` from [`hsmc_plant_new`]; `cmd` valid.
#[no_mangle]
pub unsafe extern "C" fn hsmc_plant_step(plant: *mut HsmcPlant, cmd: *const HsmcCommand) -> i32 {
    guard(|| {
        let p = get(plant, "plant")?;
        let c = get_ref(cmd, "cmd")?;
        let u = Input::new(c.fz, c.torque[0], c.torque[1], c.torque[2]);
        p.0.step(&u).map_err(|e| invalid(e.to_string()))
    })
}

/// The plant's true state (12 doubles) into `x`.
///
/// # Safety
/// `plant` from [`hsmc_plant_new`]; `x` points to 12 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn hsmc_plant_state(plant: *const HsmcPlant, x: *mut f64) -> i32 {
    guard(|| {
        let p = get_ref(plant, "plant")?;
        *array_mut::<12>(x, "x")? = (*p.0.state()).into();
        Ok(())
    })
}

/// The plant's control period `ts` (s) into `*ts`.
///
/// # Safety
/// `plant` from [`hsmc_plant_new`]; `ts` writable.
#[no_mangle]
pub unsafe extern "C" fn hsmc_plant_period(plant: *const HsmcPlant, ts: *mut f64) -> i32 {
    guard(|| {
        let p = get_ref(plant, "plant")?;
        *get(ts, "ts")? = p.0.ts();
        Ok(())
    })
}
/// Frees a plant (NULL is ignored).
///
/// # Safety
/// `plant` from [`hsmc_plant_new`], not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn hsmc_plant_free(plant: *mut HsmcPlant) {
    if !plant.is_null() {
        // SAFETY: made by Box::into_raw in hsmc_plant_new.
        drop(unsafe { Box::from_raw(plant) });
    }
}
