//! The interactive report: one self-contained `report.html` with uPlot
//! (assets/uplot/, vendored at [`UPLOT_VERSION`]), our page script and the
//! data inlined, so that it opens offline and can be mailed. Tabs: the
//! flights (every signal, controllers overlaid, the path in 3D), the
//! leaderboard, the fault suite, Monte Carlo distributions and any HTML
//! section (deviations, ablation).

pub mod decimate;
pub mod flights;
pub mod from_dir;
pub mod tables;

use base64::Engine as _;
use hsmc_core::controllers::ControllerKind;
use serde::Serialize;

/// The vendored uPlot's version (assets/uplot/README.md).
pub const UPLOT_VERSION: &str = "1.6.32";
const UPLOT_JS: &str = include_str!("../../assets/uplot/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("../../assets/uplot/uPlot.min.css");
const PAGE_JS: &str = include_str!("../../assets/report.js");
const PAGE_CSS: &str = include_str!("../../assets/report.css");

/// The whole page's data, serialised into it as JSON.
#[derive(Serialize, Debug)]
pub struct Page {
    pub title: String,
    /// HTML under the title.
    pub intro: String,
    /// Every controller any tab shows: the toggles, colours and labels.
    pub controllers: Vec<Controller>,
    pub tabs: Vec<Tab>,
}

/// A controller as the page shows it: its name keys the data, its label is
/// what the reader sees.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct Controller {
    pub name: String,
    pub label: String,
    /// CSS colour, the same as in the PNG figures.
    pub colour: String,
}

impl Controller {
    pub fn of(kind: ControllerKind) -> Self {
        let [r, g, b] = kind.colour();
        Self {
            name: kind.name().into(),
            label: kind.label().into(),
            colour: format!("#{r:02x}{g:02x}{b:02x}"),
        }
    }

    /// By command-line name; a name no table entry has (a user's own
    /// controller in a CSV) is shown as itself in grey.
    pub fn named(name: &str) -> Self {
        ControllerKind::from_name(name).map_or_else(
            || Self {
                name: name.into(),
                label: name.into(),
                colour: "#777777".into(),
            },
            Self::of,
        )
    }
}

/// One tab of the page.
#[derive(Serialize, Debug)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Tab {
    /// Flights: one view per scenario (and preset), each with its charts.
    Flights {
        id: String,
        title: String,
        views: Vec<flights::View>,
    },
    /// `leaderboard.json` verbatim (every number as the file has it), with
    /// the set point's physical floor.
    Leaderboard {
        id: String,
        title: String,
        cells: Box<serde_json::value::RawValue>,
        /// The numbers of a cell the table shows (the studies' list).
        columns: &'static [hsmc_studies::leaderboard::CellColumn],
        floor: Option<tables::Floor>,
    },
    /// Fault-suite tables (one per scenario), shown as a heat map.
    Faults {
        id: String,
        title: String,
        suites: Vec<tables::FaultSuite>,
    },
    /// Monte Carlo batches: one histogram per metric, controllers overlaid.
    Histograms {
        id: String,
        title: String,
        groups: Vec<tables::HistogramGroup>,
    },
    /// Tuning runs: each evaluation's cost and the tuned gains.
    Tuning {
        id: String,
        title: String,
        runs: Vec<tables::TuningRun>,
    },
    Html {
        id: String,
        title: String,
        html: String,
    },
}

impl Tab {
    pub fn id(&self) -> &str {
        match self {
            Tab::Flights { id, .. }
            | Tab::Leaderboard { id, .. }
            | Tab::Faults { id, .. }
            | Tab::Histograms { id, .. }
            | Tab::Tuning { id, .. }
            | Tab::Html { id, .. } => id,
        }
    }
}

/// Little-endian `f32`s in base64 (NaN for a gap): a third of the size of
/// decimal text, parsed without a JSON number per sample. Seven significant
/// digits, more than a chart or a readout shows.
pub fn f32_base64(values: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values
        .into_iter()
        .flat_map(|v| (v as f32).to_le_bytes())
        .collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// HTML-escapes text.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

impl Page {
    /// Adds the controllers a tab shows that the page does not list yet.
    pub fn add_controllers(&mut self, names: impl IntoIterator<Item = String>) {
        for n in names {
            if !self.controllers.iter().any(|c| c.name == n) {
                self.controllers.push(Controller::named(&n));
            }
        }
    }

    /// The self-contained HTML page.
    pub fn render(&self) -> String {
        // `<` only occurs inside JSON strings, where \u003c means the same:
        // no `</script>` in the data can end its element.
        let data = serde_json::to_string(self)
            .unwrap_or_else(|_| "{}".into())
            .replace('<', "\\u003c");
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
             <meta name=\"generator\" content=\"hsmc {version}, uPlot {UPLOT_VERSION}\">\
             <title>{title}</title>\n<style>{UPLOT_CSS}\n{PAGE_CSS}</style></head>\n<body>\
             <noscript>This report draws its charts with JavaScript.</noscript>\
             <div id=\"app\"></div>\n<script id=\"hsmc-data\" type=\"application/json\">{data}</script>\n\
             <script>{UPLOT_JS}</script>\n<script>{PAGE_JS}</script>\n</body></html>\n",
            version = env!("CARGO_PKG_VERSION"),
            title = esc(&self.title),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_round_trip_through_base64_f32() {
        let s = f32_base64([1.5, -2.25, f64::NAN]);
        let b = base64::engine::general_purpose::STANDARD.decode(s).unwrap();
        let v: Vec<f32> = b
            .chunks(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(&v[..2], &[1.5, -2.25]);
        assert!(v[2].is_nan());
    }

    #[test]
    fn data_cannot_close_its_script_element() {
        let page = Page {
            title: "a <b>".into(),
            intro: "</script><script>alert(1)</script>".into(),
            controllers: vec![Controller::of(ControllerKind::Ahsmc)],
            tabs: vec![],
        };
        let html = page.render();
        let data = html.split("id=\"hsmc-data\"").nth(1).unwrap();
        let data = &data[..data.find("</script>").unwrap()];
        assert!(data.contains("\\u003c/script>"));
        assert!(html.contains("<title>a &lt;b&gt;</title>"));
        assert_eq!(page.controllers[0].colour.len(), 7);
    }
}
