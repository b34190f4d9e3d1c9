//! References: the paper's three scenarios (paper-model.md §7) with analytic
//! derivatives. Waypoint and CSV references (which allocate) live in hsmc-sim
//! and implement the same [`Reference`] trait.

use crate::math::{cos, sin};
use core::f64::consts::PI;

/// Reference `[x, y, z, psi]` and its first three time derivatives.
/// The jerk is used by the attitude loop's reference accelerations.
/// Generic over the float type; the scenarios sample in `f64` and
/// [`RefSample::cast`] rounds for an `f32` controller.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RefSample<T = f64> {
    pub pos: [T; 4],
    pub vel: [T; 4],
    pub acc: [T; 4],
    pub jerk: [T; 4],
}

impl RefSample {
    /// The same sample in another float type.
    pub fn cast<T: crate::Real>(&self) -> RefSample<T> {
        RefSample {
            pos: self.pos.map(T::lit),
            vel: self.vel.map(T::lit),
            acc: self.acc.map(T::lit),
            jerk: self.jerk.map(T::lit),
        }
    }

    /// A constant reference (all derivatives zero).
    pub const fn hold(pos: [f64; 4]) -> Self {
        Self {
            pos,
            vel: [0.0; 4],
            acc: [0.0; 4],
            jerk: [0.0; 4],
        }
    }
}

/// A time-parametrized reference.
pub trait Reference {
    /// Reference at time `t` (s).
    fn sample(&self, t: f64) -> RefSample;
}

/// The paper's three scenarios.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Scenario {
    /// Scenario 1: set point [12, 12, 12, 0.5], 15 s.
    #[cfg_attr(feature = "clap", value(alias = "1"))]
    Setpoint,
    /// Scenario 2: x = sin(pi t/5), y = -1 + cos(pi t/5), z = t/2, psi = 0.5, 60 s.
    #[cfg_attr(feature = "clap", value(alias = "2"))]
    Trajectory,
    /// Scenario 3: six 10-s steps of a square at 3 m altitude, 60 s.
    #[cfg_attr(feature = "clap", value(alias = "3"))]
    Square,
}

/// The six set points of scenario 3, each held for [`SQUARE_STEP`] seconds.
pub const SQUARE_POINTS: [[f64; 4]; 6] = [
    [3.0, 3.0, 3.0, 0.2],
    [1.5, 3.0, 3.0, 0.2],
    [1.5, 1.5, 3.0, 0.2],
    [3.0, 1.5, 3.0, 0.4],
    [3.0, 3.0, 3.0, 0.4],
    [3.0, 3.0, 0.0, 0.4],
];
/// Duration of each step of scenario 3 (s).
pub const SQUARE_STEP: f64 = 10.0;

impl Scenario {
    pub const ALL: [Scenario; 3] = [Scenario::Setpoint, Scenario::Trajectory, Scenario::Square];

    /// Name used on the command line and in file names.
    pub const fn name(self) -> &'static str {
        match self {
            Scenario::Setpoint => "setpoint",
            Scenario::Trajectory => "trajectory",
            Scenario::Square => "square",
        }
    }

    /// Parses a name or the paper's number (`1`, `2`, `3`).
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "setpoint" | "1" => Some(Scenario::Setpoint),
            "trajectory" | "2" => Some(Scenario::Trajectory),
            "square" | "3" => Some(Scenario::Square),
            _ => None,
        }
    }

    /// Default simulated duration (s).
    pub const fn duration(self) -> f64 {
        match self {
            Scenario::Setpoint => 15.0,
            Scenario::Trajectory | Scenario::Square => 60.0,
        }
    }

    /// Whether the reference is piecewise constant (step metrics apply).
    pub const fn is_stepwise(self) -> bool {
        !matches!(self, Scenario::Trajectory)
    }
}

impl Reference for Scenario {
    fn sample(&self, t: f64) -> RefSample {
        match self {
            Scenario::Setpoint => RefSample::hold([12.0, 12.0, 12.0, 0.5]),
            Scenario::Trajectory => {
                let w = PI / 5.0;
                let (s, c) = (sin(w * t), cos(w * t));
                RefSample {
                    pos: [s, -1.0 + c, 0.5 * t, 0.5],
                    vel: [w * c, -w * s, 0.5, 0.0],
                    acc: [-w * w * s, -w * w * c, 0.0, 0.0],
                    jerk: [-w * w * w * c, w * w * w * s, 0.0, 0.0],
                }
            }
            Scenario::Square => {
                let k = if t <= 0.0 {
                    0
                } else {
                    ((t / SQUARE_STEP) as usize).min(5)
                };
                RefSample::hold(SQUARE_POINTS[k])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trajectory_derivatives_match_finite_differences() {
        let s = Scenario::Trajectory;
        let h = 1e-5;
        for &t in &[0.0, 1.3, 7.7, 44.0] {
            let (a, b, c) = (s.sample(t - h), s.sample(t), s.sample(t + h));
            for i in 0..4 {
                assert!(((c.pos[i] - a.pos[i]) / (2.0 * h) - b.vel[i]).abs() < 1e-6);
                assert!(((c.vel[i] - a.vel[i]) / (2.0 * h) - b.acc[i]).abs() < 1e-6);
                assert!(((c.acc[i] - a.acc[i]) / (2.0 * h) - b.jerk[i]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn square_steps_every_ten_seconds() {
        let s = Scenario::Square;
        assert_eq!(s.sample(0.0).pos, SQUARE_POINTS[0]);
        assert_eq!(s.sample(9.99).pos, SQUARE_POINTS[0]);
        assert_eq!(s.sample(10.0).pos, SQUARE_POINTS[1]);
        assert_eq!(s.sample(59.99).pos, SQUARE_POINTS[5]);
        assert_eq!(s.sample(75.0).pos, SQUARE_POINTS[5]);
        assert_eq!(s.sample(25.0).vel, [0.0; 4]);
    }

    #[test]
    fn names_and_numbers_parse() {
        for s in Scenario::ALL {
            assert_eq!(Scenario::from_name(s.name()), Some(s));
        }
        assert_eq!(Scenario::from_name("3"), Some(Scenario::Square));
        assert_eq!(Scenario::from_name("circle"), None);
    }
}
