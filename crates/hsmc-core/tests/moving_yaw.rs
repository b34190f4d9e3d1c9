//! References whose yaw moves, flown by every controller of the table on
//! the paper's plant with the true state fed back: the yaw follows a ramp
//! and a sinusoid, and the yaw-rate and yaw-acceleration feed-forward of
//! the reference is what removes the lag (flying the same reference with
//! them zeroed lags measurably), so a controller that drops or mis-signs
//! them fails here. Every built-in scenario holds yaw, so nothing else
//! flies these terms.

use hsmc_core::controllers::{AnyController, Controller, ControllerKind};
use hsmc_core::flight::FlightConfig;
use hsmc_core::mixer::apply_actuators;
use hsmc_core::model::{rk4_step, Disturbance};
use hsmc_core::reference::RefSample;
use hsmc_core::{idx, State};

/// The yaw reference: ramp ψ = a t, or sinusoid ψ = a sin(ω t).
#[derive(Clone, Copy)]
enum Yaw {
    Ramp(f64),
    Sine(f64, f64),
}

impl Yaw {
    /// ψ, ψ̇, ψ̈, ψ⃛ at `t`.
    fn at(self, t: f64) -> [f64; 4] {
        match self {
            Yaw::Ramp(a) => [a * t, a, 0.0, 0.0],
            Yaw::Sine(a, w) => {
                let (s, c) = (w * t).sin_cos();
                [a * s, a * w * c, -a * w * w * s, -a * w * w * w * c]
            }
        }
    }
}

/// Flies `kind` for `t_end` s on a hover at (0.5, −0.3, 1) with the yaw of
/// `yaw` (its derivatives in the reference if `feed_forward`); the RMS yaw
/// error over the last half and the largest position error there.
fn fly(kind: ControllerKind, yaw: Yaw, feed_forward: bool, t_end: f64) -> (f64, f64) {
    let cfg = FlightConfig {
        controller: kind,
        ..FlightConfig::default()
    };
    let mut c = AnyController::new(kind, &cfg.gains, &cfg.vehicle, cfg.ts);
    let mut x = State::zeros();
    x[idx::Z] = 1.0;
    let steps = (t_end / cfg.ts).round() as usize;
    let (mut sq, mut n, mut worst_pos) = (0.0, 0usize, 0.0f64);
    for k in 0..steps {
        let t = k as f64 * cfg.ts;
        let y = yaw.at(t);
        let keep = if feed_forward { 1.0 } else { 0.0 };
        let r = RefSample {
            pos: [0.5, -0.3, 1.0, y[0]],
            vel: [0.0, 0.0, 0.0, keep * y[1]],
            acc: [0.0, 0.0, 0.0, keep * y[2]],
            jerk: [0.0, 0.0, 0.0, keep * y[3]],
        };
        let out = c.update(&x, &r);
        let act = apply_actuators(&cfg.vehicle, &cfg.rotors, &out.u);
        x = rk4_step(&x, &act.u, &cfg.vehicle, &Disturbance::default(), cfg.ts);
        assert!(
            x.iter().all(|v| v.is_finite()),
            "{} diverged at {t} s",
            kind.name()
        );
        if t >= t_end / 2.0 {
            let e = x[idx::PSI] - y[0];
            sq += e * e;
            n += 1;
            let dp =
                ((x[idx::X] - 0.5).powi(2) + (x[idx::Y] + 0.3).powi(2) + (x[idx::Z] - 1.0).powi(2))
                    .sqrt();
            worst_pos = worst_pos.max(dp);
        }
    }
    ((sq / n as f64).sqrt(), worst_pos)
}

/// RMS yaw error over the last 6 s of 12 (rad), with the feed-forward, on
/// the ramp ψ = 0.4 t and the sinusoid ψ = 0.8 sin(1.5 t), as measured on
/// the paper's plant and gains. The three HSMC laws share the PD-SMC yaw
/// loop, so they agree. A ramp tracked to one period's lag reads 0.4 · ts
/// = 4e-3. Bounds are 1.25 times these: a change of gains or plant moves
/// them (re-measure and update), a dropped or mis-signed feed-forward
/// term moves them several times over.
const WITH: [(&str, f64, f64); 6] = [
    ("ahsmc", 8.592e-3, 3.734e-2),
    ("ihsmc", 8.592e-3, 3.734e-2),
    ("chsmc", 8.592e-3, 3.734e-2),
    ("pid", 4.000e-3, 7.615e-3),
    ("sosmc", 2.554e-3, 3.868e-2),
    ("se3", 4.000e-3, 8.589e-3),
];

#[test]
fn every_controller_follows_a_moving_yaw_with_its_feed_forward() {
    // One row per controller of the table; the `example-controller`
    // feature's demonstration entry is checked by scripts/example_controller.sh.
    // The paper's plant and gains: the controllers the paper vehicle's
    // lists fly (the firmware and PX4 controllers fly real airframes).
    let table: Vec<&str> = ControllerKind::defaults(false)
        .map(ControllerKind::name)
        .filter(|n| *n != "example")
        .collect();
    assert_eq!(WITH.map(|w| w.0).to_vec(), table, "one row per controller");
    for (name, ramp, sine) in WITH {
        let kind = ControllerKind::from_name(name).unwrap();
        for (yaw, want) in [(Yaw::Ramp(0.4), ramp), (Yaw::Sine(0.8, 1.5), sine)] {
            let (with, pos) = fly(kind, yaw, true, 12.0);
            let (without, _) = fly(kind, yaw, false, 12.0);
            assert!(
                with <= 1.25 * want && with >= want / 1.25,
                "{name}: yaw RMS {with:.4e} rad, measured {want:.4e}"
            );
            assert!(
                without > 5.0 * with,
                "{name}: without the feed-forward {without:.4e} rad, with it {with:.4e}"
            );
            // Turning must not pull the vehicle off its hover point.
            assert!(
                pos < 0.05,
                "{name}: {pos:.3e} m off the hover point while turning"
            );
        }
    }
}
