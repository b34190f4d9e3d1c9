//! Fuzzing the inputs with proptest: the TOML configuration (arbitrary text,
//! and the default configuration with values replaced at random) and the
//! CSV readers (noise file, reference file, Monte Carlo summaries). Each
//! input must give a value or an error, never a panic; a configuration
//! that validates must also fly a short run without a panic.
//!
//! Cases per property: `PROPTEST_CASES` (default 5000 here; docs/robustness.md
//! states the count CI runs).

use hsmc_core::controllers::ControllerKind;
use hsmc_sim::config::Interpolation;
use hsmc_sim::runner::{run_spec, spec_for, Log};
use hsmc_sim::user_reference::{ReferenceSource, Waypoints};
use hsmc_sim::Config;
use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5000)
}

/// Values that break parsers and range checks.
fn nasty_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("1e-320".to_string()),
        Just("\"\"".to_string()),
        Just("\"custom\"".to_string()),
        Just("[]".to_string()),
        Just("[1, 2]".to_string()),
        Just("true".to_string()),
        Just("{}".to_string()),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        "[a-z_\\[\\]\"=., 0-9-]{0,12}",
    ]
}

/// The default configuration as TOML with up to four values replaced.
fn mutated_config() -> impl Strategy<Value = String> {
    let base = Config::default().to_toml();
    let n = base.lines().count();
    proptest::collection::vec((0..n, nasty_value()), 1..5).prop_map(move |edits| {
        let mut lines: Vec<String> = base.lines().map(str::to_string).collect();
        for (i, v) in edits {
            if let Some((k, _)) = lines[i].split_once(" = ") {
                lines[i] = format!("{k} = {v}");
            } else {
                lines[i] = v;
            }
        }
        lines.join("\n")
    })
}

/// A plausible value for a fault field (so that many entries validate).
fn plausible(field: &'static str) -> BoxedStrategy<String> {
    match field {
        "velocity" => (-30.0..30.0f64, -30.0..30.0f64, -5.0..5.0f64)
            .prop_map(|(a, b, c)| format!("[{a}, {b}, {c}]"))
            .boxed(),
        "channels" => {
            proptest::sample::subsequence(vec!["\"x\"", "\"z\"", "\"psi\"", "\"xd\""], 1..3)
                .prop_map(|v| format!("[{}]", v.join(", ")))
                .boxed()
        }
        "rotor" => (1..5u32).prop_map(|r| r.to_string()).boxed(),
        "rate_hz" => prop_oneof![Just("20.0"), Just("50.0"), Just("100.0"), Just("10.0")]
            .prop_map(str::to_string)
            .boxed(),
        "fraction" | "loss" => (0.0..1.0f64).prop_map(|v| v.to_string()).boxed(),
        // Within the fuzz flights' 0.5 s, so the faults act.
        "start" | "duration" => (0.0..0.4f64).prop_map(|v| v.to_string()).boxed(),
        _ => (0.0..20.0f64).prop_map(|v| v.to_string()).boxed(),
    }
}

/// Fault entries of a random kind with its fields mostly plausible, some
/// replaced by nasty values or fields of other kinds.
fn fault_toml() -> impl Strategy<Value = String> {
    const KINDS: [(&str, &[&str]); 10] = [
        ("wind", &["velocity", "start"]),
        ("gust", &["velocity", "duration"]),
        ("turbulence", &["wind_speed_20ft", "altitude", "airspeed"]),
        ("dropout", &["channels", "duration"]),
        ("outliers", &["fraction", "sigma", "channels"]),
        ("bias", &["value", "channels"]),
        ("drift", &["value", "channels"]),
        ("rate", &["rate_hz", "channels"]),
        ("rotor_loss", &["rotor", "loss", "start"]),
        ("motor_lag", &["tau", "start"]),
    ];
    let all: Vec<&'static str> = vec![
        "velocity",
        "wind_speed_20ft",
        "altitude",
        "airspeed",
        "channels",
        "value",
        "fraction",
        "sigma",
        "rate_hz",
        "rotor",
        "loss",
        "tau",
        "start",
        "duration",
    ];
    (0..KINDS.len())
        .prop_flat_map(move |k| {
            let (kind, fields) = KINDS[k];
            let values: Vec<BoxedStrategy<(String, String)>> = fields
                .iter()
                .map(|&f| {
                    prop_oneof![4 => plausible(f), 1 => nasty_value()]
                        .prop_map(move |v| (f.to_string(), v))
                        .boxed()
                })
                .collect();
            let extra = proptest::collection::vec(
                (proptest::sample::select(all.clone()), nasty_value()),
                0..2,
            );
            (
                Just(kind),
                values,
                prop_oneof![3 => Just(vec![]), 1 => extra],
            )
        })
        .prop_map(|(kind, fields, extra)| {
            let mut s = format!("[[faults]]\nkind = \"{kind}\"\n");
            for (f, v) in fields {
                s += &format!("{f} = {v}\n");
            }
            for (f, v) in extra {
                s += &format!("{f} = {v}\n");
            }
            s
        })
}

/// Parses; if valid, flies 0.5 s of every controller on the set point.
fn parse_and_fly(text: &str) {
    let Ok(cfg) = Config::from_toml_str(text, "fuzz.toml") else {
        return;
    };
    let src = ReferenceSource::Scenario(hsmc_core::reference::Scenario::Setpoint);
    for kind in ControllerKind::ALL {
        let Ok(resolved) = cfg.resolve(kind, "setpoint") else {
            continue;
        };
        let mut spec = spec_for(&resolved, &src, kind);
        spec.duration = spec.duration.min(0.5);
        let r = run_spec(&spec, Log::Keep);
        if std::env::var("FUZZ_COUNT").is_ok() {
            eprintln!("FLEW");
        }
        // Whatever happened, the rows kept are finite up to a divergence.
        for row in &r.rows {
            assert!(row.t.is_finite());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics_the_config_parser(text in "\\PC{0,200}") {
        let _ = Config::from_toml_str(&text, "fuzz.toml");
    }

    #[test]
    fn mutated_configs_parse_validate_and_fly_without_panic(text in mutated_config()) {
        parse_and_fly(&text);
    }

    #[test]
    fn random_faults_parse_validate_and_fly_without_panic(faults in proptest::collection::vec(fault_toml(), 1..3)) {
        parse_and_fly(&faults.concat());
    }

    #[test]
    fn csv_readers_never_panic(
        header in prop_oneof![
            Just("t,n".to_string()), Just("t,x,y,z".to_string()), Just("t,x,y,z,psi".to_string()),
            Just(hsmc_sim_header()), "[a-z,_]{0,30}",
        ],
        rows in proptest::collection::vec(proptest::collection::vec(nasty_value(), 0..6), 0..6),
    ) {
        let dir = std::env::temp_dir().join(format!("hsmc-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("{:x}.csv", rand_name(&header, &rows)));
        let body: String = rows.iter().map(|r| r.join(",") + "\n").collect();
        std::fs::write(&path, format!("{header}\n{body}")).unwrap();
        let _ = hsmc_sim::output::read_noise_csv(&path, 0.01);
        for i in [Interpolation::Hold, Interpolation::Linear, Interpolation::Smooth] {
            let _ = Waypoints::from_csv(&path, i);
        }
        let _ = hsmc_sim::montecarlo::read_csv_rows(&path, true);
        let _ = std::fs::remove_file(&path);
    }
}

fn hsmc_sim_header() -> String {
    "scenario,controller,preset,base_seed,batch_runs,perturb,index,seed,rmse_x,rmse_y,rmse_z,rmse_psi,final_x,final_y,final_z,final_psi,max_abs_s,diverged,diverged_at,mass,ixx,iyy,izz,drag_x,drag_y,drag_z".to_string()
}

fn rand_name(h: &str, rows: &[Vec<String>]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut s = std::collections::hash_map::DefaultHasher::new();
    h.hash(&mut s);
    rows.hash(&mut s);
    std::thread::current().id().hash(&mut s);
    s.finish()
}
