//! The flight loop for firmware written in C (`include/hsmc.h`, its
//! `hsmc_fc32_*` functions): `FlightController<f32>` created in memory the
//! caller gives (a `static`), stepped in floats. No `std`, no allocation,
//! nothing that panics: a null pointer, an unknown name or memory that holds
//! no flight loop is refused with a code. The host's library (`hsmc-ffi`)
//! exports the same functions beside its own.

use crate::config::default_flight_config;
use core::ffi::{c_char, CStr};
use core::mem::{align_of, size_of};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight::{FlightController, Measurement};
use hsmc_core::params::AirframeName;
use hsmc_core::reference::RefSample;
use hsmc_core::State;

/// Success.
pub const HSMC_OK: i32 = 0;
/// A null pointer, a string that is not UTF-8, or an unknown name.
pub const HSMC_INVALID_ARGUMENT: i32 = 1;
/// The configuration text was refused (the message names the field).
pub const HSMC_INVALID_CONFIG: i32 = 2;
/// An internal error (a bug): caught before it crossed into C.
pub const HSMC_INTERNAL_ERROR: i32 = 3;

/// Bytes of [`HsmcFc32Memory`]: an f32 flight loop fits (checked below).
pub const HSMC_FC32_MEMORY_BYTES: usize = 4096;

/// Memory for one f32 flight loop, given by the caller (a `static` of the
/// firmware, zeroed or not).
#[repr(C, align(8))]
pub struct HsmcFc32Memory {
    pub bytes: [u8; HSMC_FC32_MEMORY_BYTES],
}

/// Reference position `[x, y, z, psi]` and its first three derivatives,
/// in floats.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HsmcReference32 {
    pub pos: [f32; 4],
    pub vel: [f32; 4],
    pub acc: [f32; 4],
    pub jerk: [f32; 4],
}

/// One period's command, in floats.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HsmcCommand32 {
    /// Total thrust after the limits (N).
    pub fz: f32,
    /// Body torques C1, C2, C3 (N·m).
    pub torque: [f32; 3],
    /// Rotor speeds through the inverse mixer (rad/s).
    pub rotor_speed: [f32; 4],
    /// Thrust clamped or a rotor speed outside its limits.
    pub saturated: bool,
    /// Part of the measurement was not fused (non-finite, gated, refused).
    pub measurement_rejected: bool,
}

/// What the memory holds once created: a mark, then the flight loop.
#[repr(C)]
struct Slot {
    mark: u64,
    fc: FlightController<f32>,
}

/// "hsmc-f32" in ASCII.
const MARK: u64 = 0x6873_6d63_2d66_3332;

const _: () = assert!(
    size_of::<Slot>() <= HSMC_FC32_MEMORY_BYTES
        && align_of::<Slot>() <= align_of::<HsmcFc32Memory>()
);

/// The name at `p`, if it is a NUL-terminated UTF-8 string.
///
/// # Safety
/// `p` is null or NUL-terminated.
unsafe fn name<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// The created flight loop in `memory`, if there is one.
///
/// # Safety
/// `memory` is null or points to an `HsmcFc32Memory`.
unsafe fn slot<'a>(memory: *mut HsmcFc32Memory) -> Option<&'a mut Slot> {
    if memory.is_null() {
        return None;
    }
    // SAFETY: aligned and large enough (the assertion above). The mark is
    // read on its own first (any 8 bytes are a u64); only a slot that
    // [`hsmc_fc32_create`] wrote carries it, and only then is the memory
    // taken as a flight loop.
    let mark = unsafe { core::ptr::read(memory as *const u64) };
    (mark == MARK).then(|| unsafe { &mut *(memory as *mut Slot) })
}

/// Creates the flight loop of `controller` ("ahsmc", ...; the host's
/// `hsmc_controller_name` lists them) for `airframe` ("paper",
/// "crazyflie", "hummingbird"; `hsmc_airframe_name`) in `memory`: the
/// default configuration's (the paper EKF, gated; the paper's gains) on
/// the airframe's nominal vehicle and rotors, at 100 Hz. On the paper's
/// airframe it is the host's `hsmc_fc_new(controller, NULL,
/// HsmcPrecision_F32)`.
///
/// # Safety
/// `memory` is null or points to an `HsmcFc32Memory` no one else uses;
/// `controller` and `airframe` are null or NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn hsmc_fc32_create(
    memory: *mut HsmcFc32Memory,
    controller: *const c_char,
    airframe: *const c_char,
) -> i32 {
    // SAFETY: the caller's contract.
    let (kind, frame) = unsafe { (name(controller), name(airframe)) };
    let Some(kind) = kind.and_then(ControllerKind::from_name) else {
        return HSMC_INVALID_ARGUMENT;
    };
    let Some(frame) = frame.and_then(AirframeName::from_name) else {
        return HSMC_INVALID_ARGUMENT;
    };
    if memory.is_null() {
        return HSMC_INVALID_ARGUMENT;
    }
    let Ok(fc) = FlightController::<f32>::new(&default_flight_config(kind, frame)) else {
        return HSMC_INVALID_CONFIG;
    };
    // SAFETY: the caller's memory, aligned and large enough.
    unsafe { (memory as *mut Slot).write(Slot { mark: MARK, fc }) };
    HSMC_OK
}

/// One control period: `y` holds 12 measured values (x, y, z, phi, theta,
/// psi, then their rates), `channels` which arrived (bit i for component
/// i; 0xFFF all), `r` the reference, `dt` the time since the last step (s).
/// Writes `*out`.
///
/// # Safety
/// `memory` as for [`hsmc_fc32_create`]; `y` is null or points to 12
/// floats; `r` and `out` are null or valid.
#[no_mangle]
pub unsafe extern "C" fn hsmc_fc32_step(
    memory: *mut HsmcFc32Memory,
    y: *const f32,
    channels: u16,
    r: *const HsmcReference32,
    dt: f32,
    out: *mut HsmcCommand32,
) -> i32 {
    if y.is_null() || r.is_null() || out.is_null() {
        return HSMC_INVALID_ARGUMENT;
    }
    // SAFETY: the caller's contract.
    let Some(s) = (unsafe { slot(memory) }) else {
        return HSMC_INVALID_ARGUMENT;
    };
    // SAFETY: non-null, 12 floats and a reference by the contract.
    let (values, r) = unsafe { (State::from(*(y as *const [f32; 12])), &*r) };
    let reference = RefSample {
        pos: r.pos,
        vel: r.vel,
        acc: r.acc,
        jerk: r.jerk,
    };
    let c = s.fc.step(&Measurement { values, channels }, &reference, dt);
    // SAFETY: non-null by the check above.
    unsafe {
        out.write(HsmcCommand32 {
            fz: c.fz,
            torque: c.torque,
            rotor_speed: c.rotor_speed,
            saturated: c.saturated,
            measurement_rejected: c.measurement_rejected,
        })
    };
    HSMC_OK
}

/// The 12 estimated values into `out`.
///
/// # Safety
/// `memory` as for [`hsmc_fc32_create`]; `out` is null or points to 12
/// writable floats.
#[no_mangle]
pub unsafe extern "C" fn hsmc_fc32_estimate(memory: *mut HsmcFc32Memory, out: *mut f32) -> i32 {
    // SAFETY: the caller's contract.
    let Some(s) = (unsafe { slot(memory) }) else {
        return HSMC_INVALID_ARGUMENT;
    };
    if out.is_null() {
        return HSMC_INVALID_ARGUMENT;
    }
    let x: [f32; 12] = (*s.fc.estimate()).into();
    // SAFETY: non-null, 12 floats by the contract.
    unsafe { (out as *mut [f32; 12]).write(x) };
    HSMC_OK
}

/// Back to the initial estimate and controller state; counters cleared.
///
/// # Safety
/// `memory` as for [`hsmc_fc32_create`].
#[no_mangle]
pub unsafe extern "C" fn hsmc_fc32_reset(memory: *mut HsmcFc32Memory) -> i32 {
    // SAFETY: the caller's contract.
    let Some(s) = (unsafe { slot(memory) }) else {
        return HSMC_INVALID_ARGUMENT;
    };
    s.fc.reset();
    HSMC_OK
}

#[cfg(test)]
mod tests {
    use super::*;

    fn memory() -> HsmcFc32Memory {
        HsmcFc32Memory {
            bytes: [0; HSMC_FC32_MEMORY_BYTES],
        }
    }

    #[test]
    fn bad_names_null_pointers_and_uncreated_memory_are_refused() {
        let mut m = memory();
        let (y, r) = ([0.0f32; 12], HsmcReference32::default());
        let mut out = HsmcCommand32 {
            fz: 7.0,
            ..HsmcCommand32::default()
        };
        unsafe {
            // Memory no one created (zeroed, then garbage) holds no loop.
            assert_eq!(
                hsmc_fc32_step(&mut m, y.as_ptr(), 0xFFF, &r, 0.01, &mut out),
                HSMC_INVALID_ARGUMENT
            );
            m.bytes = [0xA5; HSMC_FC32_MEMORY_BYTES];
            assert_eq!(hsmc_fc32_reset(&mut m), HSMC_INVALID_ARGUMENT);
            assert_eq!(out.fz, 7.0, "a refused step wrote its command");
            for (c, a) in [
                (c"pidd".as_ptr(), c"paper".as_ptr()),
                (c"ahsmc".as_ptr(), c"cf2".as_ptr()),
                (core::ptr::null(), c"paper".as_ptr()),
                (c"ahsmc".as_ptr(), core::ptr::null()),
            ] {
                assert_eq!(hsmc_fc32_create(&mut m, c, a), HSMC_INVALID_ARGUMENT);
            }
            assert_eq!(
                hsmc_fc32_create(core::ptr::null_mut(), c"ahsmc".as_ptr(), c"paper".as_ptr()),
                HSMC_INVALID_ARGUMENT
            );
            assert_eq!(
                hsmc_fc32_create(&mut m, c"se3".as_ptr(), c"crazyflie".as_ptr()),
                HSMC_OK
            );
            assert_eq!(
                hsmc_fc32_step(&mut m, core::ptr::null(), 0xFFF, &r, 0.01, &mut out),
                HSMC_INVALID_ARGUMENT
            );
            assert_eq!(
                hsmc_fc32_step(&mut m, y.as_ptr(), 0xFFF, &r, 0.01, &mut out),
                HSMC_OK
            );
            // The Crazyflie hovers on about 0.3 N.
            assert!(out.fz > 0.0 && out.fz < 1.0, "{out:?}");
            let mut x = [1.0f32; 12];
            assert_eq!(hsmc_fc32_estimate(&mut m, x.as_mut_ptr()), HSMC_OK);
            assert!(x.iter().all(|v| v.is_finite() && v.abs() < 1e-3), "{x:?}");
            assert_eq!(
                hsmc_fc32_estimate(&mut m, core::ptr::null_mut()),
                HSMC_INVALID_ARGUMENT
            );
            assert_eq!(hsmc_fc32_reset(&mut m), HSMC_OK);
        }
    }

    #[test]
    fn nan_and_huge_measurements_give_a_finite_command() {
        let mut m = memory();
        let r = HsmcReference32 {
            pos: [0.0, 0.0, 1.0, 0.0],
            ..HsmcReference32::default()
        };
        let mut out = HsmcCommand32::default();
        unsafe {
            assert_eq!(
                hsmc_fc32_create(&mut m, c"ahsmc".as_ptr(), c"paper".as_ptr()),
                HSMC_OK
            );
            // A NaN channel is dropped and counted as a rejected measurement.
            let mut y = [0.0f32; 12];
            y[2] = f32::NAN;
            assert_eq!(
                hsmc_fc32_step(&mut m, y.as_ptr(), 0xFFF, &r, 0.01, &mut out),
                HSMC_OK
            );
            assert!(out.measurement_rejected, "{out:?}");
            // Every channel NaN, then absurdly large, then a NaN dt and
            // reference: the command stays finite.
            let mut r_bad = r;
            r_bad.pos[0] = f32::NAN;
            for (y, dt, r) in [
                ([f32::NAN; 12], 0.01, &r),
                ([3e38f32; 12], 0.01, &r),
                ([0.0f32; 12], f32::NAN, &r_bad),
            ] {
                assert_eq!(
                    hsmc_fc32_step(&mut m, y.as_ptr(), 0xFFF, r, dt, &mut out),
                    HSMC_OK
                );
                let all = [out.fz, out.torque[0], out.torque[1], out.torque[2]];
                assert!(all.iter().all(|v| v.is_finite()), "{out:?}");
            }
        }
    }
}
