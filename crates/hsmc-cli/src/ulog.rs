//! The topics of a PX4 ULog that the estimator replay reads, converted
//! from PX4's frames (world NED, body FRD) to the project's (world x, y,
//! z up; body x forward, y left, z up): a rotation by π about x, which
//! negates y and z of every vector and keeps roll while negating pitch
//! and yaw.

use crate::exit::usage;
use anyhow::Result;
use hsmc_core::ins::ImuSample;
use hsmc_sim::replay::MagSample;
use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;
use yule_log::builder::ULogParserBuilder;
use yule_log::model::inst::{FieldValue, Format};
use yule_log::model::msg::UlogMessage;

/// What the replay needs of a log.
pub(crate) struct UlogFlight {
    pub(crate) imu: Vec<ImuSample>,
    pub(crate) mag: Vec<MagSample>,
    /// PX4's own attitude estimate (w, x, y, z), in PX4's frames.
    pub(crate) attitude: Vec<(f64, [f64; 4])>,
    /// `ATT_MAG_DECL` or `EKF2_MAG_DECL` (degrees, east positive), if set.
    pub(crate) declination_deg: Option<f64>,
}

/// NED/FRD to the project's frames.
fn frd(v: [f64; 3]) -> [f64; 3] {
    [v[0], -v[1], -v[2]]
}

fn array3(f: &Format, name: &str) -> Option<[f64; 3]> {
    f.fields
        .iter()
        .find(|x| &*x.name == name)
        .and_then(|x| match &x.value {
            FieldValue::ArrayF32(v) if v.len() >= 3 => {
                Some([v[0] as f64, v[1] as f64, v[2] as f64])
            }
            _ => None,
        })
}

fn array4(f: &Format, name: &str) -> Option<[f64; 4]> {
    f.fields
        .iter()
        .find(|x| &*x.name == name)
        .and_then(|x| match &x.value {
            FieldValue::ArrayF32(v) if v.len() >= 4 => {
                Some([v[0] as f64, v[1] as f64, v[2] as f64, v[3] as f64])
            }
            _ => None,
        })
}

fn int(f: &Format, name: &str) -> Option<i64> {
    f.fields
        .iter()
        .find(|x| &*x.name == name)
        .and_then(|x| match x.value {
            FieldValue::ScalarU8(v) => Some(v as i64),
            FieldValue::ScalarI32(v) => Some(v as i64),
            FieldValue::ScalarU64(v) => Some(v as i64),
            _ => None,
        })
}

/// The ULog file's magic bytes (its first seven).
const MAGIC: &[u8; 7] = b"ULog\x01\x12\x35";

/// Nesting of formats deeper than this is refused (PX4's own go 3 deep).
const MAX_NESTING: usize = 16;

/// The byte size of every format of the log's `F` messages, checked
/// before the parser sees them: a nested type that is not defined, formats
/// that contain each other, nesting deeper than [`MAX_NESTING`], or a
/// format larger than a message can hold are refused (the parser would
/// recurse without end or allocate without bound on such a log).
fn check_formats(bytes: &mut impl Read) -> Result<(), String> {
    let mut head = [0u8; 16];
    bytes
        .read_exact(&mut head)
        .map_err(|_| "shorter than a ULog header".to_string())?;
    if &head[..7] != MAGIC {
        return Err("not a ULog file (no ULog header)".into());
    }
    let mut formats: HashMap<String, Vec<(String, usize)>> = HashMap::new();
    let mut hdr = [0u8; 3];
    loop {
        match bytes.read_exact(&mut hdr) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => break,
            Err(e) => return Err(e.to_string()),
        }
        let size = u16::from_le_bytes([hdr[0], hdr[1]]) as usize;
        let mut payload = vec![0u8; size];
        if bytes.read_exact(&mut payload).is_err() {
            break; // a torn last message: the parser stops there too
        }
        if hdr[2] != b'F' {
            continue;
        }
        let text = String::from_utf8_lossy(&payload);
        let Some((name, fields)) = text.split_once(':') else {
            return Err(format!("a format without a name: '{}'", short(&text)));
        };
        let mut list = Vec::new();
        for f in fields.split(';').filter(|f| !f.trim().is_empty()) {
            let ty = f.split_whitespace().next().unwrap_or("");
            let (base, n) = match ty.split_once('[') {
                Some((b, rest)) => {
                    let n: usize = rest.trim_end_matches(']').parse().map_err(|_| {
                        format!("format {}: array size in '{}'", short(name), short(ty))
                    })?;
                    (b, n)
                }
                None => (ty, 1),
            };
            list.push((base.to_string(), n));
        }
        formats.insert(name.to_string(), list);
    }
    fn basic(t: &str) -> Option<usize> {
        Some(match t {
            "int8_t" | "uint8_t" | "char" | "bool" => 1,
            "int16_t" | "uint16_t" => 2,
            "int32_t" | "uint32_t" | "float" => 4,
            "int64_t" | "uint64_t" | "double" => 8,
            _ => return None,
        })
    }
    fn size_of(
        name: &str,
        formats: &HashMap<String, Vec<(String, usize)>>,
        sizes: &mut HashMap<String, usize>,
        path: &mut Vec<String>,
    ) -> Result<usize, String> {
        if let Some(&s) = sizes.get(name) {
            return Ok(s);
        }
        if path.iter().any(|p| p == name) {
            return Err(format!(
                "formats that contain each other ({} → {name})",
                path.join(" → ")
            ));
        }
        if path.len() >= MAX_NESTING {
            return Err(format!("formats nested deeper than {MAX_NESTING}"));
        }
        let fields = formats
            .get(name)
            .ok_or_else(|| format!("a field of the undefined type '{}'", short(name)))?;
        path.push(name.to_string());
        let mut total = 0usize;
        for (ty, n) in fields {
            let one = match basic(ty) {
                Some(s) => s,
                None => size_of(ty, formats, sizes, path)?,
            };
            total = total.saturating_add(one.saturating_mul(*n));
        }
        path.pop();
        if total == 0 || total > u16::MAX as usize {
            return Err(format!(
                "format {} of {total} bytes (a message holds 1..=65535)",
                short(name)
            ));
        }
        sizes.insert(name.to_string(), total);
        Ok(total)
    }
    let mut sizes = HashMap::new();
    let mut names: Vec<&String> = formats.keys().collect();
    names.sort();
    for name in names {
        size_of(name, &formats, &mut sizes, &mut Vec::new())?;
    }
    Ok(())
}

/// At most 40 characters of a name from the file, for a message.
fn short(s: &str) -> String {
    let s: String = s.chars().filter(|c| !c.is_control()).collect();
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s
    }
}

/// Reads `sensor_combined` (gyro, accelerometer, magnetometer) and
/// `vehicle_attitude` of the ULog at `path`; times in seconds from the
/// log's clock. A file that cannot be opened is an I/O error (exit 1);
/// a folder, a file larger than the input cap, or a damaged or hostile
/// log is bad input (exit 2), with the reason in one line.
pub(crate) fn read(path: &Path) -> Result<UlogFlight> {
    let bad = |why: String| usage(format!("--ulog {}: {why}", path.display()));
    let meta = std::fs::metadata(path).map_err(|e| bad(format!("cannot open: {e}")))?;
    if meta.is_dir() {
        return Err(bad("a folder, not a ULog file".into()));
    }
    let cap = hsmc_sim::files::MAX_INPUT_BYTES;
    if meta.len() > cap {
        return Err(bad(format!(
            "{} MiB, larger than the input cap of {} MiB",
            meta.len() >> 20,
            cap >> 20
        )));
    }
    let open = || {
        File::open(path)
            .map(|f| BufReader::new(f).take(cap))
            .map_err(|e| anyhow::anyhow!("--ulog {}: cannot open: {e}", path.display()))
    };
    check_formats(&mut open()?).map_err(|why| bad(format!("damaged: {why}")))?;
    // The parser is a dependency's: a panic on a log it was not written
    // for is a damaged log, said in one line (the hook is silenced for it).
    let file = open()?;
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parse(file)));
    std::panic::set_hook(hook);
    let out = match parsed {
        Ok(r) => r.map_err(|why| bad(format!("damaged: {why}")))?,
        Err(_) => return Err(bad("damaged: the ULog parser could not read it".into())),
    };
    if out.imu.len() < 2 {
        return Err(bad("no sensor_combined samples".into()));
    }
    Ok(out)
}

/// The topics of the log `file`.
fn parse(file: impl Read) -> Result<UlogFlight, String> {
    let parser = ULogParserBuilder::new(file)
        .include_timestamp(true)
        .set_subscription_allow_list(["sensor_combined", "vehicle_attitude"])
        .build()
        .map_err(|e| format!("not a ULog file ({})", short(&e.to_string())))?;
    let mut out = UlogFlight {
        imu: Vec::new(),
        mag: Vec::new(),
        attitude: Vec::new(),
        declination_deg: None,
    };
    let mut last_mag = None;
    for message in parser {
        let message = message.map_err(|e| short(&e.to_string()))?;
        match message {
            UlogMessage::Parameter(p) => {
                let text = p.to_string();
                for key in ["ATT_MAG_DECL: ", "EKF2_MAG_DECL: "] {
                    if let Some(v) = text.strip_prefix(key) {
                        out.declination_deg = v.trim().parse().ok().filter(|d: &f64| d.is_finite());
                    }
                }
            }
            UlogMessage::LoggedData(d) => {
                let t = d.timestamp as f64 * 1e-6;
                let f = &d.data;
                match &*f.name {
                    "sensor_combined" => {
                        let (Some(g), Some(a)) =
                            (array3(f, "gyro_rad"), array3(f, "accelerometer_m_s2"))
                        else {
                            return Err(
                                "sensor_combined has no gyro_rad or accelerometer_m_s2".into()
                            );
                        };
                        out.imu.push(ImuSample {
                            t,
                            gyro: frd(g),
                            accel: frd(a),
                            // Bits 0-2 for x, y, z (FRD's axes are ours
                            // but for their signs); absent in older logs.
                            clipped: {
                                let bits = int(f, "accelerometer_clipping").unwrap_or(0);
                                core::array::from_fn(|i| bits & (1 << i) != 0)
                            },
                        });
                        if let (Some(m), Some(rel)) = (
                            array3(f, "magnetometer_ga"),
                            int(f, "magnetometer_timestamp_relative"),
                        ) {
                            // A new sample only when its own time moves on.
                            let tm = (d.timestamp as i64).saturating_add(rel);
                            if rel != i32::MAX as i64 && last_mag != Some(tm) {
                                last_mag = Some(tm);
                                out.mag.push(MagSample {
                                    t: tm as f64 * 1e-6,
                                    m: frd(m),
                                });
                            }
                        }
                    }
                    "vehicle_attitude" => {
                        if let Some(q) = array4(f, "q") {
                            out.attitude.push((t, q));
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
    out.mag.sort_by(|a, b| a.t.total_cmp(&b.t));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A ULog header and the messages `(type, payload)`.
    fn ulog(messages: &[(u8, &[u8])]) -> Vec<u8> {
        let mut b = MAGIC.to_vec();
        b.extend([1u8; 9]);
        for (ty, p) in messages {
            b.extend((p.len() as u16).to_le_bytes());
            b.push(*ty);
            b.extend(*p);
        }
        b
    }

    fn read_bytes(name: &str, bytes: &[u8]) -> Result<UlogFlight> {
        let d = std::env::temp_dir().join(format!("hsmc-ulog-{}-{name}", std::process::id()));
        std::fs::write(&d, bytes).unwrap();
        let r = read(&d);
        let _ = std::fs::remove_file(&d);
        r
    }

    fn refused(name: &str, bytes: &[u8]) -> String {
        let e = match read_bytes(name, bytes) {
            Ok(_) => panic!("{name}: read"),
            Err(e) => e,
        };
        assert!(e.is::<crate::exit::UsageError>(), "{name}: {e}");
        let m = e.to_string();
        assert!(
            m.contains("--ulog") && !m.contains('\n') && m.len() < 300,
            "{name}: {m}"
        );
        m
    }

    /// Formats that contain each other, a format nested too deep, one of
    /// a type nobody defines and one larger than a message: refused before
    /// the parser recurses on them.
    #[test]
    fn hostile_formats_are_refused_before_parsing() {
        let m = refused("cycle", &ulog(&[(b'F', b"a:b x;"), (b'F', b"b:a y;")]));
        assert!(m.contains("contain each other"), "{m}");
        let m = refused("self", &ulog(&[(b'F', b"a:uint64_t timestamp;a[2] me;")]));
        assert!(m.contains("contain each other"), "{m}");
        let deep: Vec<String> = (0..40).map(|i| format!("f{i}:f{} x;", i + 1)).collect();
        let mut msgs: Vec<(u8, &[u8])> = deep.iter().map(|d| (b'F', d.as_bytes())).collect();
        msgs.push((b'F', b"f40:uint8_t x;"));
        let m = refused("deep", &ulog(&msgs));
        assert!(m.contains("deeper"), "{m}");
        let m = refused("undefined", &ulog(&[(b'F', b"a:nothing x;")]));
        assert!(m.contains("undefined"), "{m}");
        let m = refused("huge", &ulog(&[(b'F', b"a:uint64_t[99999999999] x;")]));
        assert!(m.contains("bytes"), "{m}");
        let m = refused("empty", &ulog(&[]));
        assert!(m.contains("no sensor_combined"), "{m}");
        let m = refused("short", b"ULog");
        assert!(m.contains("header"), "{m}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// Arbitrary bytes after a valid header, as messages or not: an
        /// answer (a flight or a one-line refusal), never a panic, a hang
        /// or an abort.
        #[test]
        fn arbitrary_bytes_never_panic(body in proptest::collection::vec(any::<u8>(), 0..2000)) {
            let mut b = ulog(&[]);
            b.extend(&body);
            if let Err(e) = read_bytes("fuzz", &b) {
                prop_assert!(e.to_string().starts_with("--ulog"));
            }
        }

        /// Messages of arbitrary types and payloads (formats, subscriptions
        /// and data among them).
        #[test]
        fn arbitrary_messages_never_panic(
            msgs in proptest::collection::vec(
                (prop::sample::select(b"FABDIMPQRSLC".to_vec()), proptest::collection::vec(any::<u8>(), 0..64)),
                0..30,
            )
        ) {
            let list: Vec<(u8, &[u8])> = msgs.iter().map(|(t, p)| (*t, p.as_slice())).collect();
            if let Err(e) = read_bytes("msgs", &ulog(&list)) {
                prop_assert!(e.to_string().starts_with("--ulog"));
            }
        }
    }

    /// Mutations of the shared PX4 log (bytes flipped, cut, repeated):
    /// each is read or refused in one line, never a panic.
    #[test]
    fn mutations_of_the_sample_log_never_panic() {
        let Some(path) = hsmc_sim::shared::shared_or_skip(
            hsmc_sim::shared::PX4_LOG,
            "mutations_of_the_sample_log_never_panic",
        ) else {
            return;
        };
        let log = std::fs::read(path).unwrap();
        // The definitions section is the first few kB: mutate there mostly.
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng
        };
        for case in 0..60 {
            let mut b = log.clone();
            let span = if case % 2 == 0 { 20_000 } else { b.len() };
            for _ in 0..(1 + next() % 8) {
                let i = 16 + (next() as usize) % (span - 16);
                b[i] = next() as u8;
            }
            if case % 5 == 0 {
                b.truncate(16 + (next() as usize) % (b.len() - 16));
            }
            if let Err(e) = read_bytes("mutant", &b) {
                assert!(e.to_string().starts_with("--ulog"), "{e}");
            }
        }
    }
}
