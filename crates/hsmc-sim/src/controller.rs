//! One controller of the table on its own, one control period at a time,
//! for checking it against another implementation (a firmware's) or
//! flying it in a loop outside the simulator: what Python's
//! `hsmc.Controller` and C's `hsmc_controller_*` hold. It sees the rigid
//! body's true state, not an estimate: no EKF, no actuator limits.

use crate::config::Config;
use hsmc_core::controllers::{AnyController, Controller, ControllerKind};
use hsmc_core::nalgebra::Vector3;
use hsmc_core::quat::euler_state_of;
use hsmc_core::reference::RefSample;

/// The rigid body's 13 values: `[x, y, z, vx, vy, vz, qw, qx, qy, qz, p,
/// q, r]` (world z up, body FLU, scalar-first quaternion, body rates).
pub const STATE_LEN: usize = 13;

/// What the controller tracks this period.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReference {
    /// Position (m), velocity (m/s), acceleration (m/s²), world frame.
    pub pos: [f64; 3],
    pub vel: [f64; 3],
    pub acc: [f64; 3],
    /// Yaw (rad) and yaw rate (rad/s).
    pub yaw: f64,
    pub yaw_rate: f64,
}

/// What it commands: collective thrust (N) along body z and the body
/// moments (N·m), before any actuator limit.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    pub thrust: f64,
    pub torque: [f64; 3],
}

/// An input the controller refused (its state is unchanged), or an output
/// that is not finite.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error("{0}: element {1} is not finite ({2})")]
    NotFinite(&'static str, usize, f64),
    #[error("t: not finite ({0})")]
    TimeNotFinite(f64),
    #[error("state: the quaternion (elements 6..10, w x y z) must have unit norm (got {0})")]
    Quaternion(f64),
    #[error("t: {t} is before the last call's {last}; reset() to start again")]
    Backwards { t: f64, last: f64 },
    #[error("the command is not finite (the controller diverged on this input)")]
    Diverged,
}

/// A controller of the table with the gains and nominal vehicle of a
/// resolved configuration, called every `simulation.ts`.
#[derive(Clone, Debug)]
pub struct StepController {
    inner: AnyController,
    ts: f64,
    last_t: Option<f64>,
}

fn finite<const N: usize>(what: &'static str, v: &[f64; N]) -> Result<(), StepError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(StepError::NotFinite(what, i, v[i])),
        None => Ok(()),
    }
}

impl StepController {
    /// `cfg` is resolved for `kind` (`Config::resolve`).
    pub fn new(cfg: &Config, kind: ControllerKind) -> Self {
        Self {
            inner: AnyController::new(kind, &cfg.controllers, &cfg.vehicle, cfg.simulation.ts),
            ts: cfg.simulation.ts,
            last_t: None,
        }
    }

    pub fn kind(&self) -> ControllerKind {
        self.inner.kind()
    }

    /// The period (s) its integrators and differences assume between calls.
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// Forgets the integrators and the previous step.
    pub fn reset(&mut self) {
        self.inner.reset();
        self.last_t = None;
    }

    /// One control period at time `t` (s) from the true `state`.
    pub fn control(
        &mut self,
        t: f64,
        state: &[f64; STATE_LEN],
        r: &StepReference,
    ) -> Result<Wrench, StepError> {
        if !t.is_finite() {
            return Err(StepError::TimeNotFinite(t));
        }
        finite("state", state)?;
        for (what, v) in [
            ("reference.pos", r.pos),
            ("reference.vel", r.vel),
            ("reference.acc", r.acc),
        ] {
            finite(what, &v)?;
        }
        finite("reference.yaw, yaw_rate", &[r.yaw, r.yaw_rate])?;
        let q = [state[6], state[7], state[8], state[9]];
        let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(StepError::Quaternion(norm));
        }
        if let Some(last) = self.last_t.filter(|&last| t < last) {
            return Err(StepError::Backwards { t, last });
        }
        let x = euler_state_of(
            &Vector3::new(state[0], state[1], state[2]),
            &Vector3::new(state[3], state[4], state[5]),
            &q,
            &Vector3::new(state[10], state[11], state[12]),
        );
        let reference = RefSample {
            pos: [r.pos[0], r.pos[1], r.pos[2], r.yaw],
            vel: [r.vel[0], r.vel[1], r.vel[2], r.yaw_rate],
            acc: [r.acc[0], r.acc[1], r.acc[2], 0.0],
            jerk: [0.0; 4],
        };
        let before = self.inner.clone();
        let u = self.inner.update(&x, &reference).u;
        if !u.iter().all(|v| v.is_finite()) {
            self.inner = before;
            return Err(StepError::Diverged);
        }
        self.last_t = Some(t);
        Ok(Wrench {
            thrust: u[0],
            torque: [u[1], u[2], u[3]],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hover() -> [f64; STATE_LEN] {
        let mut s = [0.0; STATE_LEN];
        s[2] = 1.0;
        s[6] = 1.0;
        s
    }

    /// The step controller is the table's controller on the Euler state of
    /// the rigid body: the same command as `AnyController` on that state.
    #[test]
    fn it_is_the_table_controller_on_the_euler_state() {
        let cfg = Config::default();
        for kind in ControllerKind::ALL {
            let cfg = cfg.resolve(kind, "custom").unwrap();
            let mut c = StepController::new(&cfg, kind);
            let mut s = hover();
            // A tilted, turning body: 0.1 rad about a skew axis.
            let (h, a) = (0.05f64, [0.6f64, -0.48, 0.64]);
            s[6] = h.cos();
            for i in 0..3 {
                s[7 + i] = h.sin() * a[i];
            }
            s[10] = 0.2;
            s[12] = -0.1;
            let r = StepReference {
                pos: [0.5, -0.2, 1.2],
                yaw: 0.3,
                ..Default::default()
            };
            let w = c.control(0.0, &s, &r).unwrap();
            let mut direct =
                AnyController::new(kind, &cfg.controllers, &cfg.vehicle, cfg.simulation.ts);
            let x = euler_state_of(
                &Vector3::new(s[0], s[1], s[2]),
                &Vector3::zeros(),
                &[s[6], s[7], s[8], s[9]],
                &Vector3::new(s[10], s[11], s[12]),
            );
            let u = direct.update(&x, &RefSample::hold([0.5, -0.2, 1.2, 0.3])).u;
            assert_eq!(
                [w.thrust, w.torque[0], w.torque[1], w.torque[2]],
                [u[0], u[1], u[2], u[3]],
                "{}",
                kind.name()
            );
        }
    }

    #[test]
    fn bad_input_is_refused_with_its_field() {
        let cfg = Config::default();
        let kind = ControllerKind::from_name("mellinger").unwrap();
        let mut c = StepController::new(&cfg.resolve(kind, "custom").unwrap(), kind);
        let r = StepReference::default();
        let mut s = hover();
        s[11] = f64::NAN;
        let e = c.control(0.0, &s, &r).unwrap_err().to_string();
        assert!(e.starts_with("state: element 11"), "{e}");
        s[11] = 0.0;
        s[6] = 2.0;
        assert!(c
            .control(0.0, &s, &r)
            .unwrap_err()
            .to_string()
            .contains("unit norm"));
        let mut bad = r;
        bad.acc[1] = f64::INFINITY;
        let e = c.control(0.0, &hover(), &bad).unwrap_err().to_string();
        assert!(e.starts_with("reference.acc: element 1"), "{e}");
        c.control(1.0, &hover(), &r).unwrap();
        let e = c.control(0.5, &hover(), &r).unwrap_err().to_string();
        assert!(e.contains("before the last call"), "{e}");
        c.reset();
        c.control(0.5, &hover(), &r).unwrap();
        // A finite but absurd state overflows the law: refused, not NaN.
        let mut huge = hover();
        huge[3] = 1e308;
        huge[4] = -1e308;
        assert_eq!(c.control(0.6, &huge, &r), Err(StepError::Diverged));
    }
}
