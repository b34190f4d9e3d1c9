//! The search space of `hsmc tune`: which gains of each controller are
//! tuned, their boxes, and the TOML patch that sets them.

use super::DECADES;
use hsmc_core::controllers::attitude::{PdSmcGains, PositionPdGains};
use hsmc_core::controllers::{ControllerKind, Tunable, TunableGain};
use hsmc_sim::config::Config;
use serde::Serialize;

/// One tunable gain: its TOML path under `controllers`, the elements of an
/// array field it sets (they keep their ratios to the first, e.g. the
/// paper's x and y gains), and its starting value (the first element's).
#[derive(Clone, Debug, Serialize)]
pub struct Gain {
    /// Section under `controllers` (e.g. `ahsmc`, `position_pd`).
    pub section: &'static str,
    pub field: &'static str,
    /// The array elements this gain sets (empty: a scalar field).
    pub elements: &'static [usize],
    pub initial: f64,
}

impl Gain {
    /// `section.field[elements]`.
    pub fn label(&self) -> String {
        if self.elements.is_empty() {
            format!("{}.{}", self.section, self.field)
        } else {
            let e: Vec<String> = self.elements.iter().map(|i| i.to_string()).collect();
            format!("{}.{}[{}]", self.section, self.field, e.join(","))
        }
    }

    pub fn lower(&self) -> f64 {
        self.initial * 10f64.powf(-DECADES)
    }
    pub fn upper(&self) -> f64 {
        self.initial * 10f64.powf(DECADES)
    }
}

/// The gains `hsmc tune` searches for `kind`, starting from `cfg`'s
/// values: its gains type's [`Tunable`] list, the shared position PD's and,
/// for the hierarchical laws, the attitude law's. Groups of array elements
/// move together with their ratios kept (x and y, SO-SMC's four switching
/// gains); structural switches (PID structure, sign conventions) are not
/// tuned.
pub fn search_space(cfg: &Config, kind: ControllerKind) -> Vec<Gain> {
    let mut v = all_gains(cfg, kind);
    // A gain at 0 is a structural zero (a term switched off): not tuned.
    v.retain(|g| g.initial > 0.0);
    v
}

/// Every start gain is inside the search's box, which is multiplicative
/// (10^±DECADES around the start): a negative or non-finite start has no
/// box and is refused, naming the gain, rather than left out.
pub fn check_start(
    cfg: &Config,
    kind: ControllerKind,
) -> Result<(), hsmc_sim::config::ConfigError> {
    match all_gains(cfg, kind)
        .into_iter()
        .find(|g| !(g.initial.is_finite() && g.initial >= 0.0))
    {
        Some(g) => Err(hsmc_sim::config::invalid(
            &format!("controllers.{}", g.label()),
            format!(
                "the start gain {} is outside the search's bounds (a gain > 0, searched over 10^±{DECADES} of it; 0 leaves it untuned)",
                g.initial
            ),
        )),
        None => Ok(()),
    }
}

fn all_gains(cfg: &Config, kind: ControllerKind) -> Vec<Gain> {
    let current = toml::Table::try_from(cfg.controllers).unwrap_or_default();
    let current = &current;
    let section = |name: &'static str, list: &'static [TunableGain]| {
        list.iter().map(move |t| {
            let value = current.get(name).and_then(|s| s.get(t.field));
            let first = match t.elements.first() {
                None => value,
                Some(&i) => value.and_then(|v| v.get(i)),
            };
            Gain {
                section: name,
                field: t.field,
                elements: t.elements,
                initial: first.and_then(toml::Value::as_float).unwrap_or(0.0),
            }
        })
    };
    let mut v: Vec<Gain> = section(kind.gains_section(), kind.tunable()).collect();
    if kind.uses_position_pd() {
        v.extend(section("position_pd", PositionPdGains::TUNABLE));
    }
    if kind.is_hsmc() {
        v.extend(section("attitude", PdSmcGains::TUNABLE));
    }
    v
}

/// The configuration patch (`[per_controller.<kind>.controllers.<section>]`)
/// that sets `values` (one per gain of `space`) over `cfg`.
pub fn patch(cfg: &Config, kind: ControllerKind, space: &[Gain], values: &[f64]) -> toml::Table {
    let current = toml::Table::try_from(cfg.controllers).unwrap_or_default();
    let mut sections = toml::Table::new();
    for (g, &v) in space.iter().zip(values) {
        let section = sections
            .entry(g.section)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .expect("a section is a table");
        if g.elements.is_empty() {
            section.insert(g.field.into(), toml::Value::Float(v));
        } else {
            let arr = section.entry(g.field).or_insert_with(|| {
                current
                    .get(g.section)
                    .and_then(|s| s.get(g.field))
                    .cloned()
                    .unwrap_or(toml::Value::Array(vec![]))
            });
            let start: Vec<f64> = current
                .get(g.section)
                .and_then(|s| s.get(g.field))
                .and_then(|v| v.as_array())
                .map(|a| a.iter().map(|x| x.as_float().unwrap_or(0.0)).collect())
                .unwrap_or_default();
            if let toml::Value::Array(a) = arr {
                // The group's elements keep their ratios to its first one.
                let first = start.get(g.elements[0]).copied().unwrap_or(1.0);
                for &i in g.elements {
                    if i < a.len() {
                        let ratio = start.get(i).map_or(1.0, |s| s / first);
                        a[i] = toml::Value::Float(v * ratio);
                    }
                }
            }
        }
    }
    let mut controllers = toml::Table::new();
    controllers.insert("controllers".into(), toml::Value::Table(sections));
    let mut per = toml::Table::new();
    per.insert(kind.name().into(), toml::Value::Table(controllers));
    let mut root = toml::Table::new();
    root.insert("per_controller".into(), toml::Value::Table(per));
    root
}
