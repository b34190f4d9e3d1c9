//! The search space of `hsmc tune`: which gains of each controller are
//! tuned, their boxes, and the TOML patch that sets them.

use super::DECADES;
use crate::config::Config;
use hsmc_core::controllers::ControllerKind;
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

fn scalar(section: &'static str, field: &'static str, v: f64) -> Gain {
    Gain {
        section,
        field,
        elements: &[],
        initial: v,
    }
}

fn elements(
    section: &'static str,
    field: &'static str,
    elements: &'static [usize],
    v: f64,
) -> Gain {
    Gain {
        section,
        field,
        elements,
        initial: v,
    }
}

/// The gains `hsmc tune` searches for `kind`, starting from `cfg`'s
/// values. Groups of array elements move together with their ratios kept
/// (x and y, SO-SMC's four switching gains); structural switches (PID
/// structure, sign conventions) are not tuned.
pub fn search_space(cfg: &Config, kind: ControllerKind) -> Vec<Gain> {
    let g = &cfg.controllers;
    let pd = &g.position_pd;
    let att = &g.attitude;
    let position = || {
        vec![
            elements("position_pd", "kp", &[0, 1], pd.kp[0]),
            elements("position_pd", "kd", &[0, 1], pd.kd[0]),
        ]
    };
    let attitude = || {
        vec![
            elements("attitude", "c", &[0, 1], att.c[0]),
            elements("attitude", "c", &[2], att.c[2]),
            elements("attitude", "k", &[0, 1], att.k[0]),
            elements("attitude", "k", &[2], att.k[2]),
        ]
    };
    let mut v = match kind {
        ControllerKind::Ahsmc => {
            let a = &g.ahsmc;
            vec![
                scalar("ahsmc", "c1", a.c1),
                scalar("ahsmc", "c2", a.c2),
                scalar("ahsmc", "c3", a.c3),
                scalar("ahsmc", "lambda1", a.lambda1),
                scalar("ahsmc", "lambda2", a.lambda2),
                scalar("ahsmc", "k", a.k),
                scalar("ahsmc", "eta", a.eta),
            ]
        }
        ControllerKind::Ihsmc => {
            let a = &g.ihsmc;
            vec![
                scalar("ihsmc", "c1", a.c1),
                scalar("ihsmc", "c2", a.c2),
                scalar("ihsmc", "c3", a.c3),
                scalar("ihsmc", "c4", a.c4),
                scalar("ihsmc", "c5", a.c5),
                scalar("ihsmc", "k", a.k),
                scalar("ihsmc", "eta", a.eta),
            ]
        }
        ControllerKind::Chsmc => {
            let a = &g.chsmc;
            vec![
                scalar("chsmc", "c1", a.c1),
                scalar("chsmc", "c2", a.c2),
                scalar("chsmc", "c3", a.c3),
                scalar("chsmc", "alpha", a.alpha),
                scalar("chsmc", "k", a.k),
                scalar("chsmc", "eta", a.eta),
            ]
        }
        ControllerKind::Pid => {
            let a = &g.pid;
            vec![
                scalar("pid", "kp_z", a.kp_z),
                scalar("pid", "kd_z", a.kd_z),
                elements("pid", "kp_att", &[0, 1], a.kp_att[0]),
                elements("pid", "kp_att", &[2], a.kp_att[2]),
                elements("pid", "kd_att", &[0, 1], a.kd_att[0]),
                elements("pid", "kd_att", &[2], a.kd_att[2]),
            ]
        }
        ControllerKind::Sosmc => {
            let a = &g.sosmc;
            vec![
                elements("sosmc", "c", &[0, 4], a.c[0]),
                elements("sosmc", "c", &[1, 5], a.c[1]),
                elements("sosmc", "c", &[2, 6], a.c[2]),
                elements("sosmc", "c", &[3, 7], a.c[3]),
                scalar("sosmc", "c_z", a.c_z),
                scalar("sosmc", "c_psi", a.c_psi),
                elements("sosmc", "eta", &[0, 1, 2, 3], a.eta[0]),
                elements("sosmc", "eps", &[0, 1, 2, 3], a.eps[0]),
            ]
        }
    };
    v.extend(position());
    if kind.is_hsmc() {
        v.extend(attitude());
    }
    v.retain(|g| g.initial > 0.0);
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
