//! Reading and layering configurations: TOML text or files over a preset,
//! and the per-scenario and per-controller patches of one run.

use super::{invalid, Config, ConfigError, PlantModel};
use hsmc_core::controllers::ControllerKind;
use std::path::Path;

impl Config {
    /// The configuration one run uses: this one with its `per_scenario`
    /// patch for `scenario` and then its `per_controller` patch for `kind`
    /// merged in (the patches themselves are dropped).
    pub fn resolve(&self, kind: ControllerKind, scenario: &str) -> Result<Config, ConfigError> {
        let sp = self.per_scenario.get(scenario);
        let cp = self.per_controller.get(kind.name());
        if sp.is_none() && cp.is_none() {
            let mut c = self.clone();
            c.per_controller.clear();
            c.per_scenario.clear();
            return Ok(c);
        }
        let mut base = to_table(self)?;
        base.remove("per_controller");
        base.remove("per_scenario");
        for (name, patch) in [
            (format!("per_scenario.{scenario}"), sp),
            (format!("per_controller.{}", kind.name()), cp),
        ] {
            if let Some(p) = patch {
                if let Some(nested) = ["per_scenario", "per_controller"]
                    .into_iter()
                    .find(|k| p.contains_key(*k))
                {
                    return Err(invalid(
                        &format!("{name}.{nested}"),
                        "a patch cannot hold patches of its own (it would be ignored)".into(),
                    ));
                }
                merge(&mut base, p);
                let c: Config = toml::Value::Table(base.clone())
                    .try_into()
                    .map_err(|e: toml::de::Error| invalid(&name, e.message().replace('\n', " ")))?;
                c.validate().map_err(|e| invalid(&name, e.to_string()))?;
            }
        }
        toml::Value::Table(base)
            .try_into()
            .map_err(|e: toml::de::Error| invalid("config", e.message().to_string()))
    }
}

pub(super) fn to_table(c: &Config) -> Result<toml::Table, ConfigError> {
    match toml::Value::try_from(c) {
        Ok(toml::Value::Table(t)) => Ok(t),
        Ok(_) => Err(invalid("config", "is not a table".into())),
        Err(e) => Err(invalid("config", e.to_string())),
    }
}

/// Parses a TOML patch; the error names `file` and the line.
pub(super) fn parse_patch(text: &str, file: &str) -> Result<toml::Table, ConfigError> {
    text.parse().map_err(|e| parse_error(&e, text, file))
}

/// A configuration file's name and its text: read within the input cap,
/// UTF-8, or an error naming the file.
pub(crate) fn read_config_text(path: &Path) -> Result<(String, String), ConfigError> {
    let name = path.display().to_string();
    let io = |source| ConfigError::Io {
        file: name.clone(),
        source,
    };
    let bytes = crate::files::read_capped(path).map_err(io)?;
    let text = String::from_utf8(bytes).map_err(|_| io(std::io::Error::other("not UTF-8 text")))?;
    Ok((name, text))
}

pub(crate) fn parse_error(e: &toml::de::Error, text: &str, file: &str) -> ConfigError {
    parse_error_at(e, text, file, true)
}

/// [`parse_error`], naming the line only where `lines` (a text the user
/// wrote); else the field, found by [`locate`].
fn parse_error_at(e: &toml::de::Error, text: &str, file: &str, lines: bool) -> ConfigError {
    let line = e
        .span()
        .filter(|_| lines)
        .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
    let mut msg = e.message().replace('\n', " ");
    if line.is_none() {
        // Some schema errors (an array of the wrong length) carry no
        // position: find the field by trying the keys one by one.
        if let Some(field) = text.parse::<toml::Table>().ok().and_then(|t| locate(&t)) {
            msg = format!("{field}: {msg}");
        }
    }
    ConfigError::Parse {
        file: file.to_string(),
        msg: match line {
            Some(l) => format!("line {l}: {msg}"),
            None => msg,
        },
    }
}

/// The dotted name of the first value of `patch` that the schema refuses
/// on its own (the deepest such key).
fn locate(patch: &toml::Table) -> Option<String> {
    fn refused(path: &[&str], v: &toml::Value) -> bool {
        let mut value = v.clone();
        for k in path.iter().rev() {
            let mut t = toml::Table::new();
            t.insert((*k).to_string(), value);
            value = toml::Value::Table(t);
        }
        value.try_into::<Config>().is_err()
    }
    fn walk<'a>(path: &mut Vec<&'a str>, t: &'a toml::Table) -> Option<String> {
        for (k, v) in t {
            path.push(k);
            if refused(path, v) {
                if let toml::Value::Table(sub) = v {
                    if let Some(f) = walk(path, sub) {
                        return Some(f);
                    }
                }
                return Some(path.join("."));
            }
            path.pop();
        }
        None
    }
    walk(&mut Vec::new(), patch)
}

/// The airframe a patch names (`[vehicle] airframe`), if the schema knows
/// it (any other name is left for the schema to refuse).
fn patch_airframe(patch: &toml::Table) -> Option<hsmc_core::params::AirframeName> {
    patch
        .get("vehicle")
        .and_then(|v| v.get("airframe"))
        .and_then(|n| n.as_str())
        .and_then(hsmc_core::params::AirframeName::from_name)
}

/// A patch that names another airframe (`[vehicle] airframe`) lays that
/// airframe's nominal `[vehicle]`, `[rotors]`, `[fleet]` and plant model
/// (a real airframe's rigid body) under itself, so that the
/// values it sets beside the name override the airframe's. A name the
/// schema does not know is left for it to refuse.
fn airframe_layer(
    current: &Config,
    base: &mut toml::Table,
    patch: &toml::Table,
) -> Result<(), ConfigError> {
    let Some(name) = patch_airframe(patch).filter(|n| *n != current.vehicle.airframe) else {
        return Ok(());
    };
    let (vehicle, rotors) = hsmc_core::rigid_body::airframes::nominal(name);
    let layer = Config {
        vehicle,
        rotors,
        ..Config::default()
    };
    let mut t = to_table(&layer)?;
    t.retain(|k, _| k == "vehicle" || k == "rotors");
    // The layout and the desaturation are left out of the TOML at their
    // defaults: back from an X airframe to the paper's they must be set.
    if let Some(toml::Value::Table(r)) = t.get_mut("rotors") {
        let layout = match rotors.layout {
            hsmc_core::params::RotorLayout::Plus => "plus",
            hsmc_core::params::RotorLayout::X => "x",
        };
        r.insert("layout".into(), layout.into());
        let desaturation = match rotors.desaturation {
            hsmc_core::params::Desaturation::Clamp => "clamp",
            hsmc_core::params::Desaturation::YawFirst => "yaw-first",
        };
        r.insert("desaturation".into(), desaturation.into());
    }
    // Unless the patch names the plant (`model = "paper"` flies the
    // 12-state model with a real airframe's parameters).
    let model = PlantModel::for_airframe(name);
    let mut plant = toml::Table::new();
    plant.insert("model".into(), model.name().into());
    t.insert("plant".into(), toml::Value::Table(plant));
    // The fleet variation of a real airframe; none for the paper's.
    let fleet = if name.is_paper() {
        super::FleetConfig::default()
    } else {
        super::FleetConfig::REAL_AIRFRAME
    };
    match toml::Value::try_from(fleet) {
        Ok(f) => t.insert("fleet".into(), f),
        Err(e) => return Err(invalid("fleet", e.to_string())),
    };
    merge(base, &t);
    Ok(())
}

/// Deep merge of `patch` into `base` (tables merge, other values replace).
pub(super) fn merge(base: &mut toml::Table, patch: &toml::Table) {
    for (k, v) in patch {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(p)) => merge(b, p),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

impl Config {
    /// Parses TOML text over the defaults; unknown or mistyped fields are
    /// errors naming the field and line.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ConfigError> {
        Self::default().overlay_toml(text, file)
    }

    /// Parses TOML text over this configuration (a preset): the text names
    /// only what it changes. Every controller/scenario patch is checked too.
    pub fn overlay_toml(&self, text: &str, file: &str) -> Result<Self, ConfigError> {
        self.overlay_toml_as(text, file, None)
    }

    /// [`Config::overlay_toml`] where a front end's flag names the
    /// airframe (`--airframe`, Python's `airframe=`): the flag wins over
    /// the text's own `[vehicle] airframe`, whose other values stay.
    pub fn overlay_toml_as(
        &self,
        text: &str,
        file: &str,
        airframe: Option<&str>,
    ) -> Result<Self, ConfigError> {
        self.overlay_text(text, file, airframe, true)
    }

    /// [`Config::overlay_toml_as`] for a text the caller never wrote (a
    /// Python dict turned into TOML): an error names the field, never a
    /// line of that text.
    pub fn overlay_generated(
        &self,
        text: &str,
        file: &str,
        airframe: Option<&str>,
    ) -> Result<Self, ConfigError> {
        self.overlay_text(text, file, airframe, false)
    }

    fn overlay_text(
        &self,
        text: &str,
        file: &str,
        airframe: Option<&str>,
        lines: bool,
    ) -> Result<Self, ConfigError> {
        let mut patch = parse_patch(text, file)?;
        // Check names and types against the schema with the file's own spans.
        let _: Config = toml::from_str(text).map_err(|e| parse_error_at(&e, text, file, lines))?;
        if let (Some(a), Some(toml::Value::Table(v))) = (airframe, patch.get_mut("vehicle")) {
            if v.contains_key("airframe") {
                v.insert("airframe".into(), toml::Value::String(a.to_string()));
            }
        }
        self.overlay_table(&patch, file)
    }

    /// Merges an already parsed patch over this configuration; the result
    /// is validated, with every controller/scenario patch.
    pub fn overlay_table(&self, patch: &toml::Table, file: &str) -> Result<Self, ConfigError> {
        let mut base = to_table(self)?;
        airframe_layer(self, &mut base, patch)?;
        let airframe = patch_airframe(patch).unwrap_or(self.vehicle.airframe);
        let gains = super::gains::gains_layer(self, airframe, patch)?;
        if let Some(old) = &gains.remove {
            super::gains::remove(&mut base, old);
        }
        if let Some(new) = &gains.lay {
            merge(&mut base, new);
        }
        merge(&mut base, patch);
        let cfg: Config = toml::Value::Table(base)
            .try_into()
            .map_err(|e: toml::de::Error| {
                let msg = e.message().replace('\n', " ");
                ConfigError::Parse {
                    file: file.to_string(),
                    // The merged value carries no position: name the field.
                    msg: match locate(patch) {
                        Some(field) => format!("{field}: {msg}"),
                        None => msg,
                    },
                }
            })?;
        cfg.validate()?;
        for kind in ControllerKind::ALL {
            for sc in ["setpoint", "trajectory", "square", "custom"] {
                cfg.resolve(kind, sc)?;
            }
        }
        Ok(cfg)
    }

    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        Self::default().overlay_file(path)
    }

    /// Reads a TOML file over this configuration (a preset).
    pub fn overlay_file(&self, path: &Path) -> Result<Self, ConfigError> {
        self.overlay_file_as(path, None)
    }

    /// [`Config::overlay_file`], the flag's airframe winning
    /// ([`Config::overlay_toml_as`]).
    pub fn overlay_file_as(
        &self,
        path: &Path,
        airframe: Option<&str>,
    ) -> Result<Self, ConfigError> {
        let (name, text) = read_config_text(path)?;
        self.overlay_toml_as(&text, &name, airframe)
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("the configuration is always representable as TOML")
    }
}

#[cfg(test)]
mod tests {
    use crate::config::Config;
    use hsmc_core::params::AirframeName;

    /// A front end's airframe wins over the file's `[vehicle] airframe`,
    /// and the file's other values stay; without a flag the file's holds.
    #[test]
    fn the_airframe_flag_wins_over_the_file() {
        let file = "[vehicle]\nairframe = \"hummingbird\"\ngravity = 9.8\n";
        // As a front end lays --airframe under the file.
        let crazyflie = Config::default()
            .overlay_toml("[vehicle]\nairframe = \"crazyflie\"\n", "airframe")
            .unwrap();
        let flag = crazyflie
            .overlay_toml_as(file, "f.toml", Some("crazyflie"))
            .unwrap();
        assert_eq!(flag.vehicle.airframe, AirframeName::Crazyflie);
        assert_eq!(flag.vehicle.mass, crazyflie.vehicle.mass);
        assert_eq!(flag.vehicle.gravity, 9.8);
        let file_only = Config::default().overlay_toml(file, "f.toml").unwrap();
        assert_eq!(file_only.vehicle.airframe, AirframeName::Hummingbird);
        assert!(file_only.vehicle.mass > 10.0 * crazyflie.vehicle.mass);
    }

    /// A rigid body whose rotors cannot hover it, or cannot let it
    /// descend, is refused naming the rotors' limit.
    #[test]
    fn rotors_that_cannot_hover_the_rigid_body_are_refused() {
        let base = "[vehicle]\nairframe = \"hummingbird\"\n[plant]\nmodel = \"rigid-body\"\n";
        assert!(Config::default().overlay_toml(base, "t").is_ok());
        for (rotors, field, why) in [
            ("[rotors]\nw_max = 100.0\n", "rotors.w_max", "cannot lift"),
            (
                "[rotors]\nw_min = 1000.0\nw_max = 5000.0\n",
                "rotors.w_min",
                "cannot descend",
            ),
        ] {
            let e = Config::default()
                .overlay_toml(&format!("{base}{rotors}"), "t")
                .unwrap_err()
                .to_string();
            assert!(e.contains(field) && e.contains(why), "{e}");
        }
    }
}
