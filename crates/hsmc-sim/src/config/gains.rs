//! Which gains a configuration flies: a real airframe's own tuned gains
//! by default, or the paper's published gains (`gains = "paper"`,
//! `--gains paper`). The tuned gains are laid under a patch whenever it
//! changes the airframe or the choice, so every front end (a flag, a
//! file's `[vehicle] airframe`, Python's `airframe=`) gets the same.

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

/// The tuned gains built in, by the airframe they were tuned on (the
/// repository's `configs/<airframe>/tuned.toml` links to these files,
/// which `configs/regenerate-airframes.sh` writes), with the name to show.
const TUNED: [(AirframeName, &str, &str); 2] = [
    (
        AirframeName::Crazyflie,
        include_str!("../../configs/crazyflie/tuned.toml"),
        "configs/crazyflie/tuned.toml",
    ),
    (
        AirframeName::Hummingbird,
        include_str!("../../configs/hummingbird/tuned.toml"),
        "configs/hummingbird/tuned.toml",
    ),
];

/// The tuned gains a real airframe flies (those of
/// [`AirframeName::tuned_as`]), with the name to show; None for the
/// paper's vehicle.
pub fn airframe_tuned(airframe: AirframeName) -> Option<(&'static str, &'static str)> {
    let tuned_on = airframe.tuned_as()?;
    let (_, text, name) = TUNED.iter().find(|(a, ..)| *a == tuned_on)?;
    Some((text, name))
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

/// What a patch changes in the gains laid under a configuration: the
/// values of the gains laid before to take out, and those to lay under
/// the patch instead.
#[derive(Default)]
pub(super) struct GainsLayer {
    pub(super) remove: Option<toml::Table>,
    pub(super) lay: Option<toml::Table>,
}

/// The gains of `airframe` (the one the patch leaves) and of the choice
/// `patch` leaves, in place of those of `current` (when either changes).
pub(super) fn gains_layer(
    current: &Config,
    airframe: AirframeName,
    patch: &toml::Table,
) -> Result<GainsLayer, ConfigError> {
    // A value the schema does not take is left for it to refuse.
    let source = patch
        .get("gains")
        .and_then(|g| g.clone().try_into::<GainsSource>().ok())
        .unwrap_or(current.gains);
    let before = laid(current.vehicle.airframe, current.gains);
    let after = laid(airframe, source);
    if before.map(|b| b.1) == after.map(|a| a.1) {
        return Ok(GainsLayer::default());
    }
    Ok(GainsLayer {
        remove: before.map(|(text, name)| parse(text, name)).transpose()?,
        lay: after.map(|(text, name)| parse(text, name)).transpose()?,
    })
}

fn parse(text: &str, name: &str) -> Result<toml::Table, ConfigError> {
    text.parse()
        .map_err(|e: toml::de::Error| invalid(name, e.message().trim().to_string()))
}

/// Removes from `base` every value `laid` sets (and the tables it leaves
/// empty).
pub(super) fn remove(base: &mut toml::Table, laid: &toml::Table) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use hsmc_core::controllers::ControllerKind;

    fn se3(cfg: &Config) -> hsmc_core::controllers::se3::Se3Gains {
        let kind = ControllerKind::from_name("se3").unwrap();
        cfg.resolve(kind, "setpoint").unwrap().controllers.se3
    }

    #[test]
    fn a_real_airframe_flies_its_tuned_gains_unless_told_paper() {
        let paper = Config::default();
        let cf = paper
            .overlay_toml("[vehicle]\nairframe = \"crazyflie\"\n", "f")
            .unwrap();
        // configs/crazyflie/tuned-se3.toml, and the rigid body it was tuned on.
        assert_eq!(se3(&cf).kp_att, 321.0294500989733);
        assert_eq!(cf.plant.model, super::super::PlantModel::RigidBody);
        let published = cf.overlay_toml("gains = \"paper\"\n", "f").unwrap();
        assert!(published.per_controller.is_empty());
        assert_eq!(se3(&published), se3(&paper));
        // A gain the patch sets beside the airframe wins over the tuned one.
        let own = paper
            .overlay_toml(
                "[vehicle]\nairframe = \"crazyflie\"\n[per_controller.se3.controllers.se3]\nkp_att = 1.0\n",
                "f",
            )
            .unwrap();
        assert_eq!(
            (se3(&own).kp_att, se3(&own).kd_att),
            (1.0, 110.58571612803894)
        );
        // Back on the paper's vehicle: its paper gains and plant again.
        let back = cf
            .overlay_toml("[vehicle]\nairframe = \"paper\"\n", "f")
            .unwrap();
        assert!(back.per_controller.is_empty());
        assert_eq!(back.plant.model, super::super::PlantModel::Paper);
        // Another airframe's tuned gains replace the first one's.
        let hb = cf
            .overlay_toml("[vehicle]\nairframe = \"hummingbird\"\n", "f")
            .unwrap();
        let (text, _) = airframe_tuned(AirframeName::Hummingbird).unwrap();
        let want: toml::Table = text.parse().unwrap();
        let kp = want["per_controller"]["se3"]["controllers"]["se3"]["kp_att"]
            .as_float()
            .unwrap();
        assert_eq!(se3(&hb).kp_att, kp);
        assert_ne!(kp, se3(&cf).kp_att);
    }

    /// Every real airframe of the table flies tuned gains, each set its
    /// own airframe's (a new airframe without a `tuned_as` entry here
    /// would fly the paper's gains on a vehicle they were not made for).
    #[test]
    fn every_real_airframe_has_tuned_gains() {
        for &a in AirframeName::ALL {
            assert_eq!(airframe_tuned(a).is_some(), !a.is_paper(), "{}", a.name());
        }
        for (a, _, name) in TUNED {
            assert_eq!(name, format!("configs/{}/tuned.toml", a.name()));
            assert_eq!(a.tuned_as(), Some(a));
        }
    }
}
