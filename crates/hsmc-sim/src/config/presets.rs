//! The presets `--preset` selects: `default`, the corrected model, and
//! `paper`, the published Simulink model. The paper preset is data: the
//! default with every correction of `presets/corrections.toml` reverted.

use super::Config;
use serde::Deserialize;
use std::sync::OnceLock;

/// A named preset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Preset {
    /// The corrected model (docs/deviations.md §1) with the paper's gains.
    #[default]
    Default,
    /// How the published figures were produced (docs/deviations.md §3).
    Paper,
}

impl Preset {
    pub const ALL: [Preset; 2] = [Preset::Default, Preset::Paper];

    pub const fn name(self) -> &'static str {
        match self {
            Preset::Default => "default",
            Preset::Paper => "paper",
        }
    }

    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == s)
    }

    /// The preset's configuration.
    pub fn config(self) -> Config {
        match self {
            Preset::Default => Config::default(),
            Preset::Paper => paper().clone(),
        }
    }

    /// The controllers a comparison on this preset flies on `airframe`:
    /// the default lists of the table on the default preset
    /// ([`ControllerKind::defaults`]: every entry on a real airframe); the
    /// paper's five on the paper preset, which is how the published
    /// figures were made.
    ///
    /// [`ControllerKind::defaults`]: hsmc_core::controllers::ControllerKind::defaults
    pub fn controllers(
        self,
        airframe: hsmc_core::params::AirframeName,
    ) -> Vec<hsmc_core::controllers::ControllerKind> {
        use hsmc_core::controllers::ControllerKind;
        match self {
            Preset::Default => ControllerKind::defaults(!airframe.is_paper()).collect(),
            Preset::Paper => ControllerKind::paper().collect(),
        }
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One correction: a row of docs/deviations.md §1 and the configuration
/// patch that reverts it to the published model's choice.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Correction {
    pub id: String,
    pub title: String,
    /// Measured one at a time by `hsmc report`'s ablation.
    pub ablation: bool,
    /// TOML patch over the default model.
    pub revert: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CorrectionTable {
    correction: Vec<Correction>,
}

const CORRECTIONS_TOML: &str = include_str!("../presets/corrections.toml");

/// Every correction, in the order the paper preset applies them.
pub fn corrections() -> &'static [Correction] {
    static TABLE: OnceLock<Vec<Correction>> = OnceLock::new();
    TABLE.get_or_init(|| {
        toml::from_str::<CorrectionTable>(CORRECTIONS_TOML)
            .expect("presets/corrections.toml is valid (tested)")
            .correction
    })
}

/// The default model with the patches of `corrections` applied in order
/// (merged into one patch first, so the result is validated once).
pub fn with_reverted<'a>(
    corrections: impl IntoIterator<Item = &'a Correction>,
) -> Result<Config, super::ConfigError> {
    let mut patch = toml::Table::new();
    for c in corrections {
        let t = super::merge::parse_patch(&c.revert, &format!("correction {}", c.id))?;
        super::merge::merge(&mut patch, &t);
    }
    Config::default().overlay_table(&patch, "presets/corrections.toml")
}

fn paper() -> &'static Config {
    static PAPER: OnceLock<Config> = OnceLock::new();
    PAPER.get_or_init(|| {
        with_reverted(corrections()).expect("every correction's patch is valid (tested)")
    })
}

impl Config {
    /// A named preset: `default` or `paper` (see [`Preset`]).
    pub fn preset(name: &str) -> Option<Config> {
        Preset::from_name(name).map(Preset::config)
    }

    /// The `paper` preset: the default model with every correction reverted.
    pub fn paper() -> Config {
        paper().clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_unique_and_every_patch_is_valid_alone() {
        let cs = corrections();
        assert!(cs.len() >= 20);
        for (i, c) in cs.iter().enumerate() {
            assert!(
                cs[..i].iter().all(|o| o.id != c.id),
                "duplicate id {}",
                c.id
            );
            with_reverted([c]).unwrap_or_else(|e| panic!("correction {}: {e}", c.id));
        }
    }

    /// The data migration: the preset built from the table equals the
    /// preset the Rust code built before (`hsmc config --print --preset
    /// paper`, recorded in tests/golden/paper_preset.toml).
    #[test]
    fn default_with_every_correction_reverted_is_the_paper_preset() {
        let recorded = include_str!("../../tests/golden/paper_preset.toml");
        let want = Config::from_toml_str(recorded, "paper_preset.toml").unwrap();
        assert_eq!(Config::paper(), want);
        assert_eq!(with_reverted(corrections()).unwrap(), want);
        assert_eq!(Preset::Paper.config(), want);
        // No correction is idle: each one alone changes the default model
        // (some are then overridden in the preset: #18 sets the PID gains
        // that #17 reverts, #25 the delay that #22 sets too).
        for c in corrections() {
            assert_ne!(
                with_reverted([c]).unwrap(),
                Config::default(),
                "correction {} changes nothing",
                c.id
            );
        }
    }

    /// Each correction is a row of docs/deviations.md §1 whose text names
    /// every setting its patch changes.
    #[test]
    fn every_correction_is_documented_with_its_settings() {
        // Read at run time: a file outside the crate is not compiled in.
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/deviations.md");
        let doc = std::fs::read_to_string(path).expect("docs/deviations.md beside the crates");
        let doc = doc.as_str();
        let section = &doc[..doc.find("## 2.").expect("docs/deviations.md has a §2")];
        for c in corrections() {
            let row_id: String = c.id.chars().take_while(|ch| ch.is_ascii_digit()).collect();
            let row = section
                .lines()
                .find(|l| l.starts_with(&format!("| {row_id} |")))
                .unwrap_or_else(|| panic!("no row | {row_id} | for correction {}", c.id));
            let patch: toml::Table = c.revert.parse().unwrap();
            let mut keys = Vec::new();
            leaf_keys(&patch, &mut keys);
            for k in keys {
                assert!(
                    row.contains(&k),
                    "row {row_id} does not name `{k}` of correction {}",
                    c.id
                );
            }
        }
    }

    fn leaf_keys(t: &toml::Table, out: &mut Vec<String>) {
        for (k, v) in t {
            match v {
                toml::Value::Table(inner) => leaf_keys(inner, out),
                _ => out.push(k.clone()),
            }
        }
    }
}
