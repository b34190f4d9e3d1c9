//! docs/equations.md names, for each paper equation, the file and the
//! function that hold it and the tests that check it: every file it names
//! exists, and every function or test it names is a `fn` of that file (or,
//! named without a file, of some file of the workspace).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every `.rs` file under `dir`, by its path from the workspace.
fn sources(dir: &Path, root: &Path, out: &mut BTreeMap<String, String>) {
    for entry in std::fs::read_dir(dir).expect("readable source folder") {
        let path = entry.expect("folder entry").path();
        if path.is_dir() {
            sources(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let rel = path.strip_prefix(root).expect("under the workspace");
            let text = std::fs::read_to_string(&path).expect("readable source");
            out.insert(rel.to_string_lossy().into_owned(), text);
        }
    }
}

/// The workspace path of a file as the document abbreviates it.
fn resolve(short: &str) -> String {
    const PREFIXES: [(&str, &str); 4] = [
        ("core/", "crates/hsmc-core/src/"),
        ("sim/tests/", "crates/hsmc-sim/tests/"),
        ("sim/", "crates/hsmc-sim/src/"),
        ("hsmc-report/", "crates/hsmc-report/"),
    ];
    for (short_prefix, full) in PREFIXES {
        if let Some(rest) = short.strip_prefix(short_prefix) {
            return format!("{full}{rest}");
        }
    }
    short.to_string()
}

fn defines(text: &str, name: &str) -> bool {
    let needle = format!("fn {name}");
    text.match_indices(&needle).any(|(i, _)| {
        let next = text[i + needle.len()..].chars().next();
        !next.is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

#[test]
fn every_file_and_function_equations_md_names_exists() {
    let root = workspace();
    let doc = std::fs::read_to_string(root.join("docs/equations.md")).expect("docs/equations.md");
    let mut files = BTreeMap::new();
    sources(&root.join("crates"), &root, &mut files);
    let mut missing = Vec::new();
    let mut checked = 0;
    for line in doc.lines().filter(|l| l.starts_with("| (")) {
        let cells: Vec<&str> = line.split('|').collect();
        // | eq. | label | what | function | test |: the last two name code.
        for cell in cells.iter().skip(4).take(2) {
            let mut file: Option<String> = None;
            for (k, token) in cell.split('`').enumerate() {
                if k % 2 == 0 {
                    continue; // outside backticks
                }
                if token.ends_with(".rs") {
                    let path = resolve(token);
                    if !files.contains_key(&path) {
                        missing.push(format!("file {token}"));
                    }
                    file = Some(path);
                    continue;
                }
                let is_path = token
                    .chars()
                    .all(|c| c.is_alphanumeric() || c == '_' || c == ':');
                if !is_path {
                    continue;
                }
                let name = token.rsplit("::").next().unwrap_or(token);
                let found = match &file {
                    Some(f) => files.get(f).is_some_and(|t| defines(t, name)),
                    None => files.values().any(|t| defines(t, name)),
                };
                checked += 1;
                if !found {
                    missing.push(format!(
                        "{token} (in {})",
                        file.as_deref().unwrap_or("any file")
                    ));
                }
            }
        }
    }
    assert!(
        checked > 60,
        "only {checked} names read: has the table's layout changed?"
    );
    assert!(
        missing.is_empty(),
        "docs/equations.md names what is not there: {missing:?}"
    );
}
