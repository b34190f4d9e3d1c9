//! Which gains a configuration flies: a real airframe's own tuned gains
//! by default, or the paper's published gains (`gains = "paper"`,
//! `--gains paper`). The tuned gains are laid under a patch whenever it
//! changes the airframe or the choice, so every front end (a flag, a
//! file's `[vehicle] airframe`, Python's `airframe=`) gets the same.

use super::merge::merge;
use super::{invalid, Config, ConfigError};
use hsmc_core::params::AirframeName;
use serde::{Deserialize, Serialize};

/// The gains the controllers fly with (`gains`, top level).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum GainsSource {
    /// The airframe's own: for a real airframe its tuned gains
    /// (configs/<airframe>/tuned-<controller>.toml, tuned on the
    /// rigid-body plant), for the paper's vehicle the paper's.
    #[default]
    Airframe,
    /// The paper's published gains (RotorPy's for SE3) on any airframe.
    Paper,
}

impl GainsSource {
    pub fn is_default(&self) -> bool {
        *self == GainsSource::Airframe
    }

    pub fn name(self) -> &'static str {
        match self {
            GainsSource::Airframe => "airframe",
            GainsSource::Paper => "paper",
        }
    }
}

/// The tuned gains of a real airframe, built in (the repository's
/// `configs/<airframe>/tuned.toml` links to these files, which
/// `configs/regenerate-airframes.sh` writes), with the name to show.
pub fn airframe_tuned(airframe: AirframeName) -> Option<(&'static str, &'static str)> {
    match airframe {
        AirframeName::Paper => None,
        AirframeName::Crazyflie => Some((
            include_str!("../../configs/crazyflie/tuned.toml"),
            "configs/crazyflie/tuned.toml",
        )),
        AirframeName::Hummingbird => Some((
            include_str!("../../configs/hummingbird/tuned.toml"),
            "configs/hummingbird/tuned.toml",
        )),
    }
}

/// The built-in gains a configuration on `airframe` with `source` has
/// laid under it, if any.
fn laid(airframe: AirframeName, source: GainsSource) -> Option<(&'static str, &'static str)> {
    match source {
        GainsSource::Airframe => airframe_tuned(airframe),
        GainsSource::Paper => None,
    }
}

impl Config {
    /// Which gains fly, for headings and metadata: "paper" or the
    /// airframe's tuned file ("configs/crazyflie/tuned.toml").
    pub fn gains_name(&self) -> &'static str {
        match laid(self.vehicle.airframe, self.gains) {
            Some((_, name)) => name,
            None => "paper",
        }
    }
}

/// Lays the gains of the airframe and the choice `patch` leaves under it,
/// in place of those of `current`'s (when either changes).
pub(super) fn gains_layer(
    current: &Config,
    base: &mut toml::Table,
    patch: &toml::Table,
) -> Result<(), ConfigError> {
    let airframe = patch
        .get("vehicle")
        .and_then(|v| v.get("airframe"))
        .and_then(|n| n.as_str())
        .and_then(AirframeName::from_name)
        .unwrap_or(current.vehicle.airframe);
    let source = match patch.get("gains").and_then(|g| g.as_str()) {
        Some("paper") => GainsSource::Paper,
        Some("airframe") => GainsSource::Airframe,
        // Anything else is left for the schema to refuse.
        _ => current.gains,
    };
    let before = laid(current.vehicle.airframe, current.gains);
    let after = laid(airframe, source);
    if before.map(|b| b.1) == after.map(|a| a.1) {
        return Ok(());
    }
    if let Some((text, name)) = before {
        remove(base, &parse(text, name)?);
    }
    if let Some((text, name)) = after {
        merge(base, &parse(text, name)?);
    }
    Ok(())
}

fn parse(text: &str, name: &str) -> Result<toml::Table, ConfigError> {
    text.parse()
        .map_err(|e: toml::de::Error| invalid(name, e.message().trim().to_string()))
}

/// Removes from `base` every value `laid` sets (and the tables it leaves
/// empty).
fn remove(base: &mut toml::Table, laid: &toml::Table) {
    for (k, v) in laid {
        if let (Some(toml::Value::Table(b)), toml::Value::Table(l)) = (base.get_mut(k), v) {
            remove(b, l);
            if b.is_empty() {
                base.remove(k);
            }
        } else {
            base.remove(k);
        }
    }
}
