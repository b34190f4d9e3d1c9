//! The suite's rows sized per vehicle: the vehicle-relative rows (torques,
//! the wind rows' drag, the motor lag) as the paper vehicle's share of each
//! vehicle's largest roll moment, weight or motor time constant.

use super::{standard_suite, SuiteEntry, AIRFRAME_DRAG};
use crate::config::Config;
use crate::faults::{Fault, FaultConfig};
use std::borrow::Cow;

/// The motor-lag row's lag on the paper's vehicle (s), whose plant has no
/// motor model to be a multiple of.
pub const PAPER_MOTOR_LAG: f64 = 0.05;

/// The motor-lag row on a vehicle with motors of time constant τ_m: a
/// further first-order lag of this many τ_m in series with the motors' own
/// (the rotors answer about twice as slowly).
pub const MOTOR_LAG_MULTIPLE: f64 = 1.0;

/// The roll torques of the two torque rows on the paper's vehicle (N·m):
/// half and three times the PD-SMC bound I_xx k_phi = 0.6 mN·m.
pub(super) const PAPER_TORQUE_IN_BOUND: f64 = 0.3e-3;
pub(super) const PAPER_TORQUE_3X_BOUND: f64 = 1.8e-3;

/// What the vehicle-relative rows of the suite scale with, so that a row
/// means the same severity on every airframe: torques as a share of the
/// largest roll moment, the wind rows' drag as a share of the weight, the
/// motor lag as a multiple of τ_m. Rotor loss (an efficiency), the mass and
/// inertia mismatch (per cent), the winds (m/s) and the sensor faults are
/// the same on every vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleScale {
    /// Weight m g of the plant (N).
    pub weight: f64,
    /// The largest roll moment the rotors give (N·m): every rotor on the
    /// +y side at ω_max, every one on the −y side at ω_min,
    /// ½ Σ |y_i| k_η (ω_max² − ω_min²).
    pub max_roll: f64,
    /// Motor time constant τ_m of the airframe (s; 0: no motor model).
    pub tau_m: f64,
    /// The plant takes the wind through aerodynamics of its own (RotorPy's
    /// rotor and parasitic drag on the rigid body): the wind rows add no
    /// drag there.
    pub aerodynamic: bool,
    /// The moment (N·m) about the centre of rotor 1's thrust at hover,
    /// m g / 4 times its distance from the z axis: what a loss of its
    /// thrust turns into.
    pub rotor1_hover_moment: f64,
}

impl VehicleScale {
    /// The scale of the plant `cfg` flies: its airframe (the paper's "+"
    /// vehicle on either plant, or a real airframe) with the plant's mass.
    pub fn of(cfg: &Config) -> Self {
        let a = cfg.plant_airframe();
        Self::of_airframe(&a, !cfg.plant.model.is_paper() && a.aero)
    }

    /// The paper's vehicle, the reference of every row's share.
    pub fn paper() -> Self {
        let a = hsmc_core::rigid_body::airframes::of(hsmc_core::params::AirframeName::Paper);
        Self::of_airframe(&a, false)
    }

    fn of_airframe(a: &hsmc_core::rigid_body::Airframe, aerodynamic: bool) -> Self {
        let span = a.k_eta * (a.omega_max * a.omega_max - a.omega_min * a.omega_min);
        let weight = a.mass * a.gravity;
        let r1 = a.rotor_pos[0];
        Self {
            weight,
            max_roll: 0.5 * a.rotor_pos.iter().map(|r| r.y.abs()).sum::<f64>() * span,
            tau_m: a.tau_m(),
            aerodynamic,
            rotor1_hover_moment: weight / 4.0 * r1.x.hypot(r1.y),
        }
    }

    /// The roll torque (N·m) of the row that gives the paper's vehicle
    /// (`paper`, [`Self::paper`]) `value`: the same share of the largest
    /// roll moment.
    pub fn roll_torque(&self, paper: &Self, value: f64) -> f64 {
        value * (self.max_roll / paper.max_roll)
    }

    /// The wind rows' linear drag (N·s/m), None on an aerodynamic plant:
    /// [`AIRFRAME_DRAG`] as the same share of the weight per m/s as on the
    /// paper's vehicle (`paper`, [`Self::paper`]).
    pub fn wind_drag(&self, paper: &Self) -> Option<f64> {
        (!self.aerodynamic).then(|| AIRFRAME_DRAG * (self.weight / paper.weight))
    }

    /// The motor-lag row's time constant (s).
    pub fn motor_lag(&self) -> f64 {
        if self.tau_m > 0.0 {
            MOTOR_LAG_MULTIPLE * self.tau_m
        } else {
            PAPER_MOTOR_LAG
        }
    }
}

/// The standard suite sized for the plant `cfg` flies ([`VehicleScale`]):
/// each vehicle-relative row the paper vehicle's share of this vehicle's
/// largest roll moment, weight or τ_m. A row whose value comes out as the
/// paper vehicle's keeps its words; the others say the value here and the
/// share it is.
pub fn standard_suite_on(cfg: &Config) -> Vec<SuiteEntry> {
    let scale = VehicleScale::of(cfg);
    let paper = VehicleScale::paper();
    let mut v = standard_suite();
    for e in &mut v {
        match e.name {
            "wind" | "gust" | "turbulence" => e.airframe_drag = scale.wind_drag(&paper),
            "torque_in_bound" | "torque_3x_bound" => {
                let p = e.torque.map_or(0.0, |t| t[0]);
                let t = scale.roll_torque(&paper, p);
                if t != p {
                    e.torque = Some([t, 0.0, 0.0]);
                    e.severity = Cow::Owned(format!(
                        "roll torque {} ({:.4} % of the largest roll moment {}, the paper row's share)",
                        newton_metres(t),
                        100.0 * t / scale.max_roll,
                        newton_metres(scale.max_roll),
                    ));
                }
            }
            "rotor_loss_1" if scale.rotor1_hover_moment != paper.rotor1_hover_moment => {
                e.severity = Cow::Owned(format!(
                    "rotor 1 loses 1 % of its thrust from t = 5 s ({} of torque at hover)",
                    newton_metres(0.01 * scale.rotor1_hover_moment),
                ));
            }
            "motor_lag" => {
                let tau = scale.motor_lag();
                if tau != PAPER_MOTOR_LAG {
                    e.faults = vec![FaultConfig::new(Fault::MotorLag { tau }, 0.0, 0.0)];
                    e.severity = Cow::Owned(format!(
                        "rotor speeds lag a further tau = {:.3} ms ({MOTOR_LAG_MULTIPLE} τ_m) behind the motors' own",
                        1e3 * tau
                    ));
                }
            }
            _ => {}
        }
    }
    v
}

/// A moment in N·m, mN·m or µN·m, three significant figures.
fn newton_metres(x: f64) -> String {
    let (v, unit) = if x.abs() >= 1.0 {
        (x, "N·m")
    } else if x.abs() >= 1e-3 {
        (1e3 * x, "mN·m")
    } else {
        (1e6 * x, "µN·m")
    };
    let digits = if v.abs() >= 100.0 {
        0
    } else if v.abs() >= 10.0 {
        1
    } else {
        2
    };
    format!("{v:.digits$} {unit}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fault_suite::{suite_for, with_rows};

    fn on(airframe: &str, plant: &str) -> Config {
        Config::default()
            .overlay_toml(
                &format!("[vehicle]\nairframe = \"{airframe}\"\n[plant]\nmodel = \"{plant}\"\n"),
                "test",
            )
            .unwrap()
    }

    fn row<'a>(suite: &'a [SuiteEntry], name: &str) -> &'a SuiteEntry {
        suite.iter().find(|e| e.name == name).unwrap()
    }

    fn lag(e: &SuiteEntry) -> f64 {
        match e.faults[..] {
            [FaultConfig {
                fault: Fault::MotorLag { tau },
                ..
            }] => tau,
            _ => panic!("{}: not one motor lag", e.name),
        }
    }

    /// On the paper's vehicle, either plant, the sized suite is the
    /// standard one, words and all: its outputs do not move.
    #[test]
    fn the_paper_vehicle_keeps_its_rows() {
        for cfg in [Config::default(), on("paper", "rigid-body")] {
            let sized = standard_suite_on(&cfg);
            let paper = standard_suite();
            assert_eq!(sized.len(), paper.len());
            for (a, b) in sized.iter().zip(&paper) {
                assert_eq!(
                    (a.name, &a.severity, &a.faults, a.torque, a.airframe_drag),
                    (b.name, &b.severity, &b.faults, b.torque, b.airframe_drag)
                );
            }
        }
        let p = VehicleScale::paper();
        // "+" layout: rotors 2 and 4 on the y axis at l = 0.246 m; each
        // k_t (ω_max² − ω_min²) = 8.54858e-6 (1000² − 150²) N.
        let span = 8.54858e-6 * (1000.0f64.powi(2) - 150.0f64.powi(2));
        assert!((p.max_roll - 0.246 * span).abs() < 1e-12, "{}", p.max_roll);
        assert_eq!((p.tau_m, p.aerodynamic), (0.0, false));
        // 1 % of one rotor's hover thrust at 0.246 m: the row's 12 mN·m.
        assert!((0.01 * p.rotor1_hover_moment - 0.01 * 1.96 * 9.81 / 4.0 * 0.246).abs() < 1e-15);
    }

    /// On the Crazyflie and the Hummingbird (RotorPy's X layout at arm d,
    /// ω_min = 0) the largest roll moment is two rotors at d/√2 at full
    /// thrust, √2 d k_η ω_max²; the torque rows are the paper rows' share
    /// of it, the motor lag one τ_m, and the rigid body's own aerodynamics
    /// carry the wind (no added drag), while the paper's plant gets the
    /// paper's drag as the same share of the weight.
    #[test]
    fn real_airframes_get_the_paper_rows_shares() {
        let paper_roll = 0.246 * 8.54858e-6 * (1000.0f64.powi(2) - 150.0f64.powi(2));
        for (name, d, k_eta, w_max, mass, tau_m) in [
            ("crazyflie", 0.043, 2.3e-8, 2500.0, 0.03, 0.072),
            ("hummingbird", 0.17, 5.57e-6, 1500.0, 0.5, 0.005),
        ] {
            let max_roll = std::f64::consts::SQRT_2 * d * k_eta * w_max * w_max;
            let cfg = on(name, "rigid-body");
            let s = VehicleScale::of(&cfg);
            // 1e-9: the layout writes √½ as 0.70710678118 (params::X_DIAG).
            assert!(
                (s.max_roll - max_roll).abs() < 1e-9 * max_roll,
                "{name}: {} vs {max_roll}",
                s.max_roll
            );
            let suite = suite_for(&cfg);
            for (name_of_row, paper) in [("torque_in_bound", 0.3e-3), ("torque_3x_bound", 1.8e-3)] {
                let t = row_torque(&suite, name_of_row);
                let want = paper / paper_roll * max_roll;
                assert!(
                    (t - want).abs() < 1e-9 * want,
                    "{name} {name_of_row}: {t} vs {want}"
                );
                assert!(row(&suite, name_of_row)
                    .severity
                    .contains("% of the largest roll moment"));
            }
            assert_eq!(lag(row(&suite, "motor_lag")), tau_m, "{name}");
            for w in ["wind", "gust", "turbulence"] {
                assert_eq!(row(&suite, w).airframe_drag, None, "{name} {w}");
            }
            let flat = standard_suite_on(&on(name, "paper"));
            let drag = row(&flat, "wind").airframe_drag.unwrap();
            let want = 0.3 * mass / 1.96;
            assert!((drag - want).abs() < 1e-12, "{name}: {drag} vs {want}");
            // `--fault` names the same sized rows.
            let (one, _) = with_rows(&cfg, &["torque_3x_bound", "motor_lag"]).unwrap();
            assert_eq!(
                one.noise.torque_bias[0],
                row_torque(&suite, "torque_3x_bound")
            );
            assert_eq!(one.faults, row(&suite, "motor_lag").faults);
        }
    }

    fn row_torque(suite: &[SuiteEntry], name: &str) -> f64 {
        row(suite, name).torque.unwrap()[0]
    }
}
