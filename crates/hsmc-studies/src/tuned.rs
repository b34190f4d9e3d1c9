//! The tuned gains of every controller, built in so that the leaderboard
//! and the floor's check run from any folder. The file is this crate's
//! `configs/tuned.toml` (so that the crate packages alone); the
//! repository's `configs/tuned.toml` is a link to it.

use hsmc_core::params::AirframeName;

pub const TUNED_TOML: &str = include_str!("../configs/tuned.toml");

/// The built-in tuned gains of the controllers on `airframe`: the paper's
/// vehicle's ([`TUNED_TOML`], on the paper's plant), or a real airframe's
/// on the rigid-body plant ([`hsmc_sim::config::airframe_tuned`]), with the name to show for them.
pub fn tuned_toml(airframe: AirframeName) -> (&'static str, &'static str) {
    match airframe {
        AirframeName::Paper => (TUNED_TOML, "configs/tuned.toml"),
        a => hsmc_sim::config::airframe_tuned(a)
            .expect("every real airframe has its tuned gains built in"),
    }
}

/// Checks that a tuned file sets gains only: its tables are `controllers`
/// and `per_controller.<name>.controllers`, and it sets at least one value
/// (anything else would change what the entry is compared on: the vehicle,
/// the faults, the filter).
pub fn gains_only(patch: &toml::Table, file: &str) -> Result<(), hsmc_sim::config::ConfigError> {
    let refuse = |key: String, why: &str| {
        Err(hsmc_sim::config::invalid(
            &format!("{file}: {key}"),
            why.to_string(),
        ))
    };
    let mut values = 0usize;
    for (k, v) in patch {
        match (k.as_str(), v) {
            ("controllers", toml::Value::Table(t)) => values += count(t),
            ("per_controller", toml::Value::Table(per)) => {
                for (name, p) in per {
                    let toml::Value::Table(p) = p else {
                        return refuse(format!("per_controller.{name}"), "must be a table");
                    };
                    for (key, v) in p {
                        match (key.as_str(), v) {
                            ("controllers", toml::Value::Table(t)) => values += count(t),
                            _ => {
                                return refuse(
                                    format!("per_controller.{name}.{key}"),
                                    "a tuned file may only set gains ([controllers] tables)",
                                )
                            }
                        }
                    }
                }
            }
            _ => {
                return refuse(
                    k.clone(),
                    "a tuned file may only set gains ([controllers] or [per_controller.<name>.controllers] tables)",
                )
            }
        }
    }
    if values == 0 {
        return refuse("(whole file)".into(), "sets no gain");
    }
    Ok(())
}

fn count(t: &toml::Table) -> usize {
    t.values()
        .map(|v| match v {
            toml::Value::Table(t) => count(t),
            _ => 1,
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_file_sets_gains_only_and_a_vehicle_is_refused() {
        let t: toml::Table = TUNED_TOML.parse().unwrap();
        gains_only(&t, "tuned.toml").unwrap();
        for (text, key) in [
            ("[vehicle]\nmass = 0.5\n", "vehicle"),
            ("[[faults]]\nkind = \"motor_lag\"\ntau = 0.1\n", "faults"),
            (
                "[per_controller.pid.vehicle]\nmass = 0.5\n",
                "per_controller.pid.vehicle",
            ),
            ("", "(whole file)"),
            ("[per_controller.pid.controllers]\n", "(whole file)"),
        ] {
            let t: toml::Table = text.parse().unwrap();
            let e = gains_only(&t, "t.toml").unwrap_err().to_string();
            assert!(e.contains(&format!("t.toml: {key}")), "{text}: {e}");
        }
    }
}
