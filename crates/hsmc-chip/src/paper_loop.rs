//! The paper's loop in f32: the 12-state plant (RK4, 10 sub-steps), the
//! C = I measurement with 1 mm of noise on every component, and the
//! paper EKF, gated, with AHSMC and the paper's gains: `hsmc run`'s
//! default configuration (which has no disturbances).

use crate::c_api::{
    hsmc_fc32_create, hsmc_fc32_estimate, hsmc_fc32_step, HsmcCommand32, HsmcFc32Memory,
    HsmcReference32, HSMC_FC32_MEMORY_BYTES, HSMC_OK,
};
use crate::config::default_flight_config;
use crate::noise::Gauss;
use crate::{Flight, Period, Probe, Stop, TS};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::ekf::ALL_CHANNELS;
use hsmc_core::flight::{FlightConfig, FlightController, Measurement};
use hsmc_core::model::{Disturbance, Integrator, PlantStep};
use hsmc_core::params::AirframeName;
use hsmc_core::params::VehicleParams;
use hsmc_core::reference::RefSample;
use hsmc_core::{Input, State};

/// σ of each measured component (`[noise] measurement_std`'s default).
pub const MEASUREMENT_STD: f32 = 1e-3;

/// `hsmc run`'s flight loop: AHSMC with the paper's gains over the paper
/// EKF, gated.
pub fn paper_flight_config() -> FlightConfig {
    default_flight_config(ControllerKind::Ahsmc, AirframeName::Paper)
}

/// The plant's integration (`[simulation]`'s defaults).
pub fn paper_plant() -> PlantStep {
    PlantStep {
        integrator: Integrator::Rk4,
        ts: TS,
        substeps: 10,
        ground_clamp: false,
    }
}

/// The paper's flight loop, called in Rust or through the C interface
/// ([`crate::c_api`]), in the memory a firmware would give it.
// One per flight and no allocation on the chip: the C variant holds the
// whole memory a firmware gives, as it would.
#[allow(clippy::large_enum_variant)]
enum Loop {
    Rust(FlightController<f32>),
    C(HsmcFc32Memory),
}

impl Loop {
    /// One period: the applied wrench and the estimate it flew on.
    fn step(
        &mut self,
        y: &State<f32>,
        r: &RefSample<f32>,
    ) -> Result<(Input<f32>, State<f32>), Stop> {
        let dt = TS as f32;
        match self {
            Loop::Rust(fc) => {
                let c = fc.step(&Measurement::full(*y), r, dt);
                let u = Input::new(c.fz, c.torque[0], c.torque[1], c.torque[2]);
                Ok((u, *fc.estimate()))
            }
            Loop::C(memory) => {
                let y: [f32; 12] = (*y).into();
                let r = HsmcReference32 {
                    pos: r.pos,
                    vel: r.vel,
                    acc: r.acc,
                    jerk: r.jerk,
                };
                let (mut c, mut x) = (HsmcCommand32::default(), [0.0f32; 12]);
                // SAFETY: the memory was created, the arrays are 12 floats.
                let done = unsafe {
                    [
                        hsmc_fc32_step(memory, y.as_ptr(), ALL_CHANNELS, &r, dt, &mut c),
                        hsmc_fc32_estimate(memory, x.as_mut_ptr()),
                    ]
                };
                if done != [HSMC_OK; 2] {
                    return Err(Stop::Settings("hsmc_fc32_step"));
                }
                let u = Input::new(c.fz, c.torque[0], c.torque[1], c.torque[2]);
                Ok((u, State::from(x)))
            }
        }
    }
}

/// A flight of the paper's loop: the flight loop, the plant's vehicle and
/// the noise.
pub struct PaperFlight {
    fc: Loop,
    vehicle: VehicleParams<f32>,
    noise: Gauss,
}

impl PaperFlight {
    /// The flight loop called in Rust, or (`through_c`) through the C
    /// interface.
    pub fn new(seed: u64, through_c: bool) -> Result<Self, Stop> {
        let cfg = paper_flight_config();
        let fc = if through_c {
            let mut memory = HsmcFc32Memory {
                bytes: [0; HSMC_FC32_MEMORY_BYTES],
            };
            // SAFETY: the memory is this flight's; the names are C strings.
            let made =
                unsafe { hsmc_fc32_create(&mut memory, c"ahsmc".as_ptr(), c"paper".as_ptr()) };
            if made != HSMC_OK {
                return Err(Stop::Settings("hsmc_fc32_create"));
            }
            Loop::C(memory)
        } else {
            Loop::Rust(FlightController::<f32>::new(&cfg).map_err(Stop::from)?)
        };
        Ok(Self {
            fc,
            vehicle: cfg.vehicle.cast(),
            noise: Gauss::new(seed),
        })
    }

    pub fn fly(
        &mut self,
        flight: &Flight,
        probe: &mut impl Probe,
        each: &mut impl FnMut(&Period),
    ) -> Result<(), Stop> {
        let mut x = State::<f32>::zeros();
        let none = Disturbance::<f32>::default();
        let plant = paper_plant();
        for k in 0..flight.periods {
            let t = f64::from(k) * TS;
            let y = x + State::from_fn(|_, _| self.noise.draw() * MEASUREMENT_STD);
            let r = flight.task.reference(t).cast::<f32>();
            probe.before();
            let stepped = self.fc.step(&y, &r);
            probe.after();
            let (u, estimate) = stepped?;
            each(&Period {
                k,
                truth: x.into(),
                estimate: estimate.into(),
                command: u.into(),
            });
            x = plant.advance(&x, &u, &self.vehicle, &none);
            if !x.iter().all(|v| v.is_finite()) {
                return Err(Stop::Diverged(k));
            }
        }
        Ok(())
    }
}
