//! The flight loop of the Crazyflie's out-of-tree controller behind a C
//! interface (`../src/hsmc_cf.h`): created in memory the caller gives (a
//! `static` of the firmware), stepped once per 10 ms period in SI units.
//! No allocation; no panic reaches the caller (a bad pointer or an
//! uncreated flight loop is refused with `false`).

#![no_std]

use core::mem::{align_of, size_of};
use hsmc_core::flight::{FlightController, Measurement};
use hsmc_core::reference::RefSample;

/// `HSMC_CF_MEMORY_BYTES` of the header: the flight loop's state fits.
pub const MEMORY_BYTES: usize = 4096;

/// The caller's memory (`HsmcCfMemory`).
#[repr(C, align(8))]
pub struct HsmcCfMemory {
    bytes: [u8; MEMORY_BYTES],
}

/// What the memory holds once created: a mark, then the flight loop.
#[repr(C)]
struct Slot {
    mark: u64,
    fc: FlightController<f32>,
}

/// "hsmc-cf1" in ASCII: the memory holds a created flight loop.
const MARK: u64 = 0x6873_6d63_2d63_6631;

const _: () = assert!(size_of::<Slot>() <= MEMORY_BYTES && align_of::<Slot>() <= 8);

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
    if memory.is_null() {
        return false;
    }
    let Ok(fc) = FlightController::<f32>::new(&hsmc_chip::crazyflie_flight_config()) else {
        return false;
    };
    // Safety: the memory is the caller's, aligned and large enough (the
    // assertion above).
    unsafe { (memory as *mut Slot).write(Slot { mark: MARK, fc }) };
    true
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
    if memory.is_null() || state.is_null() || reference.is_null() || command.is_null() {
        return false;
    }
    // Safety: checked non-null, aligned and large enough. The mark is read
    // on its own first (any 8 bytes are a u64); only memory that
    // `hsmc_cf_create` wrote carries it, and only then is it taken as a
    // flight loop.
    if unsafe { core::ptr::read(memory as *const u64) } != MARK {
        return false;
    }
    let (slot, s, r) = unsafe { (&mut *(memory as *mut Slot), &*state, &*reference) };
    let x = hsmc_chip::state_of(&s.position, &s.velocity, &s.euler, &s.body_rate);
    let reference = RefSample {
        pos: [r.position[0], r.position[1], r.position[2], r.yaw],
        vel: [r.velocity[0], r.velocity[1], r.velocity[2], r.yaw_rate],
        acc: [r.acceleration[0], r.acceleration[1], r.acceleration[2], 0.0],
        jerk: [0.0; 4],
    };
    let cmd = slot.fc.step(&Measurement::full(x), &reference, dt);
    // Safety: checked non-null.
    unsafe {
        command.write(HsmcCfCommand {
            thrust: cmd.fz,
            torque: cmd.torque,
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
