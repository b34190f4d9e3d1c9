//! A whole flight in f32 without `std`: the plant, the sensors and the
//! flight loop of `hsmc_core`, as the chip image (`firmware/stm32f405`)
//! flies it on an emulated STM32F405 and the host flies it beside it
//! (`examples/flights.rs`). Both print [`report`]'s text, and
//! `scripts/on_chip.sh` asks for the two to be equal to the bit.
//!
//! The flights ([`FLIGHTS`]):
//! - the paper's loop: the 12-state plant, its C = I measurement with
//!   1 mm noise, the paper EKF and AHSMC with the paper's gains
//!   ([`hsmc_core::flight::FlightController`]);
//! - the IMU loop: the Hummingbird's rigid body with its motors and
//!   rotor aerodynamics, a 500 Hz IMU and 100 Hz motion capture 20 ms
//!   late, the IMU EKF and SE3 ([`hsmc_core::flight_imu::ImuFlightController`]),
//!   each of a hover at 1 m and of the paper's square.
//!
//! No allocation: every state lives in the caller's frame or in
//! `static`s of the image.

#![no_std]

pub mod c_api;
mod config;
mod crazyflie;
mod imu_loop;
pub mod noise;
mod paper_loop;

use core::fmt::{self, Write};
use hsmc_core::reference::{RefSample, Reference, Scenario};

pub use config::{default_flight_config, GATE};
pub use crazyflie::{crazyflie_flight_config, state_of, CRAZYFLIE_RATE_HZ};
pub use imu_loop::{imu_flight_config, imu_settings, ImuFlight};
pub use paper_loop::{paper_flight_config, paper_plant, PaperFlight};

/// The flight loop a flight flies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlightLoop {
    /// The paper EKF on the paper's plant.
    Paper,
    /// The same, called through the C interface for firmware
    /// ([`c_api`]: `hsmc_fc32_create`, `hsmc_fc32_step`).
    PaperThroughC,
    /// The IMU EKF with motion capture on the Hummingbird's rigid body.
    ImuMocap,
}

/// What the vehicle is asked to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    /// Hold 1 m above the start.
    Hover,
    /// The paper's square (`Scenario::Square`).
    Square,
}

impl Task {
    pub fn reference(self, t: f64) -> RefSample {
        match self {
            Task::Hover => RefSample::hold([0.0, 0.0, 1.0, 0.0]),
            Task::Square => Scenario::Square.sample(t),
        }
    }
}

/// One flight of the chip's list.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flight {
    pub name: &'static str,
    pub flight_loop: FlightLoop,
    pub task: Task,
    /// Control periods flown (10 ms each).
    pub periods: u32,
    /// The sensors' noise seed.
    pub seed: u64,
}

/// The control period of every flight (s).
pub const TS: f64 = 0.01;

/// The flights the chip image flies, in order.
pub const FLIGHTS: [Flight; 5] = [
    Flight {
        name: "paper-hover",
        flight_loop: FlightLoop::Paper,
        task: Task::Hover,
        periods: 500,
        seed: 1,
    },
    Flight {
        name: "paper-square",
        flight_loop: FlightLoop::Paper,
        task: Task::Square,
        periods: 6000,
        seed: 1,
    },
    Flight {
        name: "paper-hover-c",
        flight_loop: FlightLoop::PaperThroughC,
        task: Task::Hover,
        periods: 500,
        seed: 1,
    },
    Flight {
        name: "imu-mocap-hover",
        flight_loop: FlightLoop::ImuMocap,
        task: Task::Hover,
        periods: 500,
        seed: 1,
    },
    Flight {
        name: "imu-mocap-square",
        flight_loop: FlightLoop::ImuMocap,
        task: Task::Square,
        periods: 6000,
        seed: 1,
    },
];

/// What one control period of a flight gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Period {
    pub k: u32,
    /// The vehicle's true 12 Euler quantities at the period's start.
    pub truth: [f32; 12],
    /// The estimate the controller flew on.
    pub estimate: [f32; 12],
    /// The applied wrench [Fz, C1, C2, C3] (N, N·m).
    pub command: [f32; 4],
}

/// What the image does around each period of the flight loop (its
/// estimator and controller, not the plant): paint the stack before it and
/// count instructions, for example. The host's does nothing.
pub trait Probe {
    fn before(&mut self) {}
    fn after(&mut self) {}
}

/// A probe that does nothing.
pub struct NoProbe;
impl Probe for NoProbe {}

/// Why a flight stopped before its last period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stop {
    /// The flight loop refused its settings (the parameter's name).
    Settings(&'static str),
    /// The plant's state stopped being finite at this period.
    Diverged(u32),
}

impl From<hsmc_core::flight::FlightError> for Stop {
    fn from(e: hsmc_core::flight::FlightError) -> Self {
        use hsmc_core::flight::FlightError;
        Stop::Settings(match e {
            FlightError::Gains(section, _) => section,
            FlightError::Period(_) => "ts",
            FlightError::Parameter(name) => name,
        })
    }
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stop::Settings(name) => write!(f, "the flight loop refused {name}"),
            Stop::Diverged(k) => write!(f, "the plant diverged at period {k}"),
        }
    }
}

/// Flies `flight`, handing each period to `each`, with `probe` around each
/// period of the flight loop.
pub fn fly(
    flight: &Flight,
    probe: &mut impl Probe,
    each: &mut impl FnMut(&Period),
) -> Result<(), Stop> {
    match flight.flight_loop {
        FlightLoop::Paper => PaperFlight::new(flight.seed, false)?.fly(flight, probe, each),
        FlightLoop::PaperThroughC => PaperFlight::new(flight.seed, true)?.fly(flight, probe, each),
        FlightLoop::ImuMocap => ImuFlight::new(flight.seed)?.fly(flight, probe, each),
    }
}

/// FNV-1a (64 bits) over the bits of every value of every period.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Digest(pub u64);

impl Default for Digest {
    fn default() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    fn word(&mut self, w: u32) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    pub fn period(&mut self, p: &Period) {
        self.word(p.k);
        let values = p.truth.iter().chain(&p.estimate).chain(&p.command);
        for v in values {
            self.word(v.to_bits());
        }
    }
}

/// A sample row every this many periods (1 s), and the last.
pub const SAMPLE_EVERY: u32 = 100;

/// The text a flight prints: a row of true position and yaw, estimated
/// position and thrust (f32 bit patterns) every second and at the end, the
/// digest of every period, and the final position and estimate error in
/// decimal.
pub fn report<W: Write>(flight: &Flight, probe: &mut impl Probe, w: &mut W) -> fmt::Result {
    writeln!(w, "flight {}", flight.name)?;
    let mut digest = Digest::default();
    let mut out = Ok(());
    let mut last = None;
    // `%`, not `is_multiple_of`: the chip's rustc (1.85) predates it.
    #[allow(clippy::manual_is_multiple_of)]
    let result = fly(flight, probe, &mut |p: &Period| {
        digest.period(p);
        if p.k % SAMPLE_EVERY == 0 || p.k + 1 == flight.periods {
            out = out.and_then(|()| row(w, p));
        }
        last = Some(*p);
    });
    out?;
    match result {
        Ok(()) => writeln!(w, "digest {} {:016x}", flight.periods, digest.0),
        Err(stop) => writeln!(w, "stopped {}: {stop}", flight.name),
    }?;
    if let Some(p) = last {
        let e = (0..3).map(|i| p.truth[i] - p.estimate[i]);
        let err = libm::sqrtf(e.map(|d| d * d).sum());
        writeln!(
            w,
            "final {} position {:.4} {:.4} {:.4} m, estimate error {:.3e} m",
            flight.name, p.truth[0], p.truth[1], p.truth[2], err
        )?;
    }
    Ok(())
}

fn row<W: Write>(w: &mut W, p: &Period) -> fmt::Result {
    write!(w, "row {}", p.k)?;
    let shown = [
        p.truth[0],
        p.truth[1],
        p.truth[2],
        p.truth[5],
        p.estimate[0],
        p.estimate[1],
        p.estimate[2],
        p.command[0],
    ];
    for v in shown {
        write!(w, " {:08x}", v.to_bits())?;
    }
    writeln!(w)
}
