//! The simulator's plant behind the C interface, for software-in-the-loop
//! tests of the flight controller.

use super::{array_mut, config, get, get_ref, guard, invalid, HsmcCommand};
use hsmc_core::{Input, State};
use hsmc_sim::config::Config;
use hsmc_sim::noise::NoiseSources;
use std::ffi::c_char;

/// The simulator's plant with its seeded noise (opaque).
pub struct HsmcPlant {
    cfg: Config,
    x: State,
    noise: NoiseSources<'static>,
}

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
        let cfg = config(config_toml)?;
        let noise = NoiseSources::new(&cfg.noise, seed);
        let x = State::from(cfg.initial.state);
        *out = Box::into_raw(Box::new(HsmcPlant { cfg, x, noise }));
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
        *y = p.noise.measure(&p.x, 12).into();
        Ok(())
    })
}

/// Integrates one control period (the configuration's `ts`, RK4 sub-steps)
/// with the thrust and torques of `cmd` held.
///
/// # Safety
/// `plant` from [`hsmc_plant_new`]; `cmd` valid.
#[no_mangle]
pub unsafe extern "C" fn hsmc_plant_step(plant: *mut HsmcPlant, cmd: *const HsmcCommand) -> i32 {
    guard(|| {
        let p = get(plant, "plant")?;
        let c = get_ref(cmd, "cmd")?;
        let u = Input::new(c.fz, c.torque[0], c.torque[1], c.torque[2]);
        if !u.iter().all(|v| v.is_finite()) {
            return Err(invalid("cmd: thrust and torques must be finite"));
        }
        let d = p.noise.disturbance();
        let next = p
            .cfg
            .simulation
            .plant()
            .advance(&p.x, &u, &p.cfg.vehicle, &d);
        // A command finite but huge (1e308) overflows the state: the
        // simulator calls this a divergence; the plant keeps its last state.
        if !next.iter().all(|v| v.is_finite()) {
            return Err(invalid(
                "cmd: the plant's state is not finite after this command (diverged); state kept",
            ));
        }
        p.x = next;
        Ok(())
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
        *array_mut::<12>(x, "x")? = p.x.into();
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
        *get(ts, "ts")? = p.cfg.simulation.ts;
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
