//! References: the paper's three scenarios (paper-model.md §7) and two a
//! real vehicle flies, with analytic derivatives. Waypoint and CSV references (which allocate) live in hsmc-sim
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

    /// The wind gusts the scenario flies through (none unless it says).
    fn gusts(&self) -> &'static [Gust] {
        &[]
    }
}

/// A 1-cosine gust of the world wind: zero at `start`, `peak` (m/s) at
/// half its `length`, zero again at `start + length` (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gust {
    pub start: f64,
    pub length: f64,
    pub peak: [f64; 3],
}

/// The gusts of the gust-hover scenario: along x, along y, then a
/// diagonal one with an updraft, 2 s each, a second of calm between. 4 m/s
/// is a strong indoor gust for a Crazyflie (a fan's draught) and a breeze
/// for a Hummingbird outdoors.
pub const HOVER_GUSTS: [Gust; 3] = [
    Gust {
        start: 3.0,
        length: 2.0,
        peak: [4.0, 0.0, 0.0],
    },
    Gust {
        start: 6.0,
        length: 2.0,
        peak: [0.0, 4.0, 0.0],
    },
    Gust {
        start: 9.0,
        length: 2.0,
        peak: [-3.0, -3.0, 1.0],
    },
];

/// The paper's three scenarios, and three that a real vehicle flies (a 1 m
/// step, a figure eight and a hover through gusts), which the paper's 12 m
/// step is not: it saturates a 30 g Crazyflie and tilts a controller
/// without a tilt limit past 80°.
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
    /// A 1 m step forward from hover: [0, 0, 1, 0] for [`STEP_AT`]
    /// seconds (the take-off from the start), then [1, 0, 1, 0], 10 s.
    Step,
    /// A figure eight at 1 m altitude, [`EIGHT_WIDTH`] wide with peak speed
    /// [`EIGHT_PEAK_SPEED`]: x = A sin ωt, y = (A/2) sin 2ωt, 20 s.
    FigureEight,
    /// Hover at [0, 0, 1, 0] (the take-off from the start) through the
    /// gusts of [`HOVER_GUSTS`], 12 s.
    GustHover,
}

/// When the step scenario steps (s).
pub const STEP_AT: f64 = 3.0;

/// Width of the figure eight along x (m): x spans ±width/2.
pub const EIGHT_WIDTH: f64 = 1.5;
/// Peak speed of the figure eight (m/s), at its centre crossings.
pub const EIGHT_PEAK_SPEED: f64 = 2.0;

/// The figure eight's amplitude A (m) and angular rate ω (rad/s): at the
/// centre ẋ = Aω and ẏ = Aω, so the peak speed is √2 A ω.
fn eight() -> (f64, f64) {
    let a = EIGHT_WIDTH / 2.0;
    (a, EIGHT_PEAK_SPEED / (core::f64::consts::SQRT_2 * a))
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
    /// The paper's three, in its order: what the reproduction, the
    /// paper vehicle's lists and every published comparison fly.
    pub const ALL: [Scenario; 3] = [Scenario::Setpoint, Scenario::Trajectory, Scenario::Square];
    /// The real-vehicle scenarios.
    pub const REAL_VEHICLE: [Scenario; 3] =
        [Scenario::Step, Scenario::FigureEight, Scenario::GustHover];
    /// The names of [`Scenario::EVERY`], for messages.
    pub const NAMES: &'static str = "setpoint, trajectory, square, step, figure-eight, gust-hover";
    /// Every scenario: the paper's, then the real-vehicle ones.
    pub const EVERY: [Scenario; 6] = [
        Scenario::Setpoint,
        Scenario::Trajectory,
        Scenario::Square,
        Scenario::Step,
        Scenario::FigureEight,
        Scenario::GustHover,
    ];

    /// Name used on the command line and in file names.
    pub const fn name(self) -> &'static str {
        match self {
            Scenario::Setpoint => "setpoint",
            Scenario::Trajectory => "trajectory",
            Scenario::Square => "square",
            Scenario::Step => "step",
            Scenario::FigureEight => "figure-eight",
            Scenario::GustHover => "gust-hover",
        }
    }

    /// Whether it is one of the paper's three.
    pub const fn in_paper(self) -> bool {
        matches!(
            self,
            Scenario::Setpoint | Scenario::Trajectory | Scenario::Square
        )
    }

    /// Parses a name or the paper's number (`1`, `2`, `3`).
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "setpoint" | "1" => Some(Scenario::Setpoint),
            "trajectory" | "2" => Some(Scenario::Trajectory),
            "square" | "3" => Some(Scenario::Square),
            "step" => Some(Scenario::Step),
            "figure-eight" => Some(Scenario::FigureEight),
            "gust-hover" => Some(Scenario::GustHover),
            _ => None,
        }
    }

    /// Default simulated duration (s).
    pub const fn duration(self) -> f64 {
        match self {
            Scenario::Setpoint => 15.0,
            Scenario::Trajectory | Scenario::Square => 60.0,
            Scenario::Step => 10.0,
            Scenario::FigureEight => 20.0,
            Scenario::GustHover => 12.0,
        }
    }

    /// Whether the reference is piecewise constant (step metrics apply).
    pub const fn is_stepwise(self) -> bool {
        !matches!(self, Scenario::Trajectory | Scenario::FigureEight)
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
            Scenario::Step if t < STEP_AT => RefSample::hold([0.0, 0.0, 1.0, 0.0]),
            Scenario::Step => RefSample::hold([1.0, 0.0, 1.0, 0.0]),
            Scenario::GustHover => RefSample::hold([0.0, 0.0, 1.0, 0.0]),
            Scenario::FigureEight => {
                let (a, w) = eight();
                let (s1, c1) = (sin(w * t), cos(w * t));
                let (s2, c2) = (sin(2.0 * w * t), cos(2.0 * w * t));
                let b = a / 2.0;
                let w2 = 2.0 * w;
                RefSample {
                    pos: [a * s1, b * s2, 1.0, 0.0],
                    vel: [a * w * c1, b * w2 * c2, 0.0, 0.0],
                    acc: [-a * w * w * s1, -b * w2 * w2 * s2, 0.0, 0.0],
                    jerk: [-a * w * w * w * c1, -b * w2 * w2 * w2 * c2, 0.0, 0.0],
                }
            }
        }
    }

    fn gusts(&self) -> &'static [Gust] {
        match self {
            Scenario::GustHover => &HOVER_GUSTS,
            _ => &[],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trajectory_derivatives_match_finite_differences() {
        for s in [Scenario::Trajectory, Scenario::FigureEight] {
            let h = 1e-5;
            for &t in &[0.0, 1.3, 7.7, 14.0] {
                let (a, b, c) = (s.sample(t - h), s.sample(t), s.sample(t + h));
                for i in 0..4 {
                    assert!(((c.pos[i] - a.pos[i]) / (2.0 * h) - b.vel[i]).abs() < 1e-6);
                    assert!(((c.vel[i] - a.vel[i]) / (2.0 * h) - b.acc[i]).abs() < 1e-6);
                    assert!(((c.acc[i] - a.acc[i]) / (2.0 * h) - b.jerk[i]).abs() < 1e-6);
                }
            }
        }
    }

    /// The figure eight is 1.5 m wide, 0.75 m deep, and 2 m/s at its
    /// fastest (the centre crossings), over one period.
    #[test]
    fn the_figure_eight_has_its_width_and_peak_speed() {
        let s = Scenario::FigureEight;
        let (mut x, mut y, mut v) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..20000 {
            let r = s.sample(k as f64 * 1e-3);
            x = x.max(r.pos[0].abs());
            y = y.max(r.pos[1].abs());
            v = v.max(r.vel[0].hypot(r.vel[1]));
        }
        assert!((2.0 * x - 1.5).abs() < 1e-6, "{x}");
        assert!((2.0 * y - 0.75).abs() < 1e-6, "{y}");
        assert!((v - 2.0).abs() < 1e-9, "{v}");
    }

    #[test]
    fn the_step_is_one_metre_forward_from_hover() {
        let s = Scenario::Step;
        assert_eq!(s.sample(0.0).pos, [0.0, 0.0, 1.0, 0.0]);
        assert_eq!(s.sample(STEP_AT - 1e-9).pos, [0.0, 0.0, 1.0, 0.0]);
        assert_eq!(s.sample(STEP_AT).pos, [1.0, 0.0, 1.0, 0.0]);
        assert_eq!(s.sample(9.0).vel, [0.0; 4]);
    }

    /// The gust hover holds 1 m; its gusts lie inside its 12 s, one after
    /// another, and no other scenario has any.
    #[test]
    fn the_gust_hover_holds_through_separate_gusts() {
        let s = Scenario::GustHover;
        assert_eq!(s.sample(0.0).pos, [0.0, 0.0, 1.0, 0.0]);
        assert_eq!(s.sample(11.0), s.sample(0.0));
        let g = s.gusts();
        assert_eq!(g.len(), 3);
        for (a, b) in g.iter().zip(&g[1..]) {
            assert!(a.start + a.length < b.start);
        }
        let last = g[2];
        assert!(last.start + last.length < s.duration());
        assert!(g.iter().all(|g| g.peak.iter().any(|&p| p != 0.0)));
        for o in Scenario::EVERY.into_iter().filter(|&o| o != s) {
            assert!(o.gusts().is_empty(), "{}", o.name());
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
        let names: [&str; 6] = Scenario::EVERY.map(Scenario::name);
        assert_eq!(Scenario::NAMES, names.join(", "));
        for s in Scenario::EVERY {
            assert_eq!(Scenario::from_name(s.name()), Some(s));
            assert_eq!(s.in_paper(), Scenario::ALL.contains(&s));
        }
        assert_eq!(Scenario::from_name("3"), Some(Scenario::Square));
        assert_eq!(Scenario::from_name("circle"), None);
    }
}
