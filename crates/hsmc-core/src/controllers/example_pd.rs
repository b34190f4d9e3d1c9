//! A small extra controller, added the way docs/architecture.md says: this
//! file (gains, law, checks) plus one entry in a controller table. With the
//! `example-controller` feature it is the table's last entry, `example`,
//! in every command and binding; the test here builds a table with the
//! production controllers and this one, and flies it.
//!
//! The law: a PD on altitude through the thrust, `z̈ = -kp e5 - kd e6 + z̈_r`
//! (so its surface `s = (kp/kd) e5 + e6` has `ṡ = -(kp/kd) s`), with the
//! shared PD-SMC attitude loop through `Hsmc<ExamplePdGains>`.

use super::gains::{check, GainError, Rule, Validate};
use super::{Hsmc, PositionLaw, Surfaces};
use crate::model::AffineTerms;
use crate::real::Real;
use crate::reference::RefSample;

#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct ExamplePdGains {
    pub kp: f64,
    pub kd: f64,
}

impl Default for ExamplePdGains {
    fn default() -> Self {
        Self { kp: 4.0, kd: 4.0 }
    }
}

impl Validate for ExamplePdGains {
    fn validate(&self) -> Result<(), GainError> {
        check(
            "kp",
            self.kp,
            Rule::Positive,
            "the PD is stable only for kp, kd > 0",
        )?;
        check(
            "kd",
            self.kd,
            Rule::Positive,
            "the PD is stable only for kp, kd > 0",
        )
    }
}

impl PositionLaw for ExamplePdGains {
    fn thrust<T: Real>(
        &self,
        e: &[T; 6],
        a: &AffineTerms<T>,
        r: &RefSample<T>,
    ) -> (T, Surfaces<T>) {
        let (kp, kd) = (T::lit(self.kp), T::lit(self.kd));
        let u = (-kp * e[4] - kd * e[5] + r.acc[2] - a.f[2]) / a.b[2];
        (u, Surfaces::new(&[self.top_surface(e)]))
    }
    fn top_surface<T: Real>(&self, e: &[T; 6]) -> T {
        T::lit(self.kp) / T::lit(self.kd) * e[4] + e[5]
    }
}

pub type ExamplePd<T = f64> = Hsmc<ExamplePdGains, T>;

impl super::gains::Tunable for ExamplePdGains {
    const TUNABLE: &'static [super::gains::TunableGain] = {
        use super::gains::TunableGain;
        &[TunableGain::scalar("kp"), TunableGain::scalar("kd")]
    };
}

#[cfg(test)]
#[allow(dead_code)] // the generated table has more than this test uses
mod tests {
    use super::super::registry::{controller_table, paper_controllers};
    use super::super::{ahsmc, cf_pid, chsmc, ihsmc, indi, mellinger, pid, px4, se3, sosmc};
    use crate::controllers::Controller as _;
    use crate::model::{integrate, Disturbance};
    use crate::params::VehicleParams;
    use crate::reference::RefSample;
    use crate::{idx, State};

    // The production table plus one entry.
    paper_controllers! {
        ExamplePd { name: "example_pd", label: "PD-example", short: "PD", colour: [0, 0, 0], in_paper: false, gains: example_pd: super::ExamplePdGains, controller: super::ExamplePd },
    }

    #[test]
    fn an_extra_table_entry_is_a_full_controller() {
        assert_eq!(
            ControllerKind::ALL.len(),
            crate::controllers::ControllerKind::ALL.len() + 1
        );
        assert_eq!(ControllerKind::paper().count(), 5);
        assert_eq!(
            ControllerKind::from_name("example_pd"),
            Some(ControllerKind::ExamplePd)
        );
        assert_eq!(ControllerKind::ExamplePd.label(), "PD-example");
        assert!(ControllerKind::ExamplePd.has_top_surface());
        assert!(!ControllerKind::Pid.has_top_surface());
        let mut gains = ControllerGains::default();
        assert_eq!(gains.validate(), Ok(()));
        gains.example_pd.kd = -1.0;
        let (section, e) = gains.validate().unwrap_err();
        assert_eq!((section, e.field), ("example_pd", "kd"));
        // Fly it: a 1 m climb with the true state fed back.
        let p = VehicleParams::default();
        let gains = ControllerGains::default();
        let mut c = AnyController::new(ControllerKind::ExamplePd, &gains, &p, 0.01);
        assert_eq!(c.kind(), ControllerKind::ExamplePd);
        let r = RefSample::hold([0.0, 0.0, 1.0, 0.0]);
        let mut x = State::zeros();
        let mut s_top = std::vec::Vec::new();
        for _ in 0..500 {
            let out = c.update(&x, &r);
            s_top.push(out.top.unwrap());
            x = integrate(&x, &out.u, &p, &Disturbance::default(), 0.01, 10);
        }
        assert!((x[idx::Z] - 1.0).abs() < 1e-2, "z = {}", x[idx::Z]);
        assert!(s_top.last().unwrap().abs() < 1e-3 * s_top[0].abs());
        let ts = top_surface(ControllerKind::ExamplePd, &gains, &x, &r).unwrap();
        assert!(ts.abs() < 1e-2);
    }
}
