//! The flight loop of the Crazyflie's out-of-tree controller behind a C
//! interface (`../src/hsmc_cf.h`), on hsmc's C interface for firmware
//! (`hsmc_chip::c_api`): the paper EKF and AHSMC with the paper's gains on
//! the Crazyflie's nominal vehicle, created in memory the caller gives (a
//! `static` of the firmware), stepped once per 10 ms period in SI units.
//! No allocation; no panic reaches the caller (a bad pointer or an
//! uncreated flight loop is refused with `false`).

#![no_std]

use hsmc_chip::c_api::{
    hsmc_fc32_create, hsmc_fc32_step, HsmcCommand32, HsmcFc32Memory, HsmcReference32,
    HSMC_FC32_MEMORY_BYTES, HSMC_OK,
};
use hsmc_core::ekf::ALL_CHANNELS;

/// `HSMC_CF_MEMORY_BYTES` of the header: hsmc's memory for one f32 flight
/// loop.
pub const MEMORY_BYTES: usize = 4096;
const _: () = assert!(MEMORY_BYTES == HSMC_FC32_MEMORY_BYTES);

/// The caller's memory (`HsmcCfMemory`): hsmc's `HsmcFc32Memory`.
pub type HsmcCfMemory = HsmcFc32Memory;

/// The vehicle's state in SI units: world x, y, z up; body x forward, y
/// left, z up.
#[repr(C)]
pub struct HsmcCfState {
    pub position: [f32; 3],
    pub velocity: [f32; 3],
    /// ZYX roll, pitch, yaw (rad).
    pub euler: [f32; 3],
    /// The gyro's body rates (rad/s).
    pub body_rate: [f32; 3],
}

/// Where the vehicle is to be: position (m), velocity (m/s), acceleration
/// (m/s²), yaw (rad) and its rate (rad/s).
#[repr(C)]
pub struct HsmcCfReference {
    pub position: [f32; 3],
    pub velocity: [f32; 3],
    pub acceleration: [f32; 3],
    pub yaw: f32,
    pub yaw_rate: f32,
}

/// The command: total thrust (N) and body torques (N·m).
#[repr(C)]
pub struct HsmcCfCommand {
    pub thrust: f32,
    pub torque: [f32; 3],
}

/// Creates the flight loop in `memory`; `false` if `memory` is null.
///
/// # Safety
/// `memory` is null or points to an `HsmcCfMemory` no one else uses.
#[no_mangle]
pub unsafe extern "C" fn hsmc_cf_create(memory: *mut HsmcCfMemory) -> bool {
    // SAFETY: the caller's contract; the names are C strings.
    unsafe { hsmc_fc32_create(memory, c"ahsmc".as_ptr(), c"crazyflie".as_ptr()) == HSMC_OK }
}

/// One control period of `dt` seconds: the command for `state` towards
/// `reference`, in `command`. `false` (and `command` untouched) if a
/// pointer is null or `memory` holds no flight loop.
///
/// # Safety
/// Each pointer is null or points to its type; `memory` was zeroed or
/// given to [`hsmc_cf_create`].
#[no_mangle]
pub unsafe extern "C" fn hsmc_cf_control(
    memory: *mut HsmcCfMemory,
    state: *const HsmcCfState,
    reference: *const HsmcCfReference,
    dt: f32,
    command: *mut HsmcCfCommand,
) -> bool {
    if state.is_null() || reference.is_null() || command.is_null() {
        return false;
    }
    // SAFETY: checked non-null; the caller's contract for the rest.
    let (s, r) = unsafe { (&*state, &*reference) };
    let y: [f32; 12] = hsmc_chip::state_of(&s.position, &s.velocity, &s.euler, &s.body_rate).into();
    let reference = HsmcReference32 {
        pos: [r.position[0], r.position[1], r.position[2], r.yaw],
        vel: [r.velocity[0], r.velocity[1], r.velocity[2], r.yaw_rate],
        acc: [r.acceleration[0], r.acceleration[1], r.acceleration[2], 0.0],
        jerk: [0.0; 4],
    };
    let mut c = HsmcCommand32::default();
    // SAFETY: `memory` by the caller's contract (refused unless created).
    if unsafe { hsmc_fc32_step(memory, y.as_ptr(), ALL_CHANNELS, &reference, dt, &mut c) }
        != HSMC_OK
    {
        return false;
    }
    // SAFETY: checked non-null.
    unsafe {
        command.write(HsmcCfCommand {
            thrust: c.fz,
            torque: c.torque,
        })
    };
    true
}

#[cfg(not(test))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // Unreachable by design (nothing here indexes or unwraps); a halt, as
    // the firmware's own Rust example does.
    loop {}
}
