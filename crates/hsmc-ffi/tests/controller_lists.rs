//! The C header and the Python docstrings list the controllers by hand
//! (comments): both must name exactly the controller table's
//! entries, in its order. They document the default build, so the check
//! is left out with the `example-controller` feature's extra entry.
#![cfg(not(feature = "example-controller"))]

use hsmc_core::controllers::ControllerKind;

/// The quoted names in `text` between `start` and the next `end`.
fn quoted_between(text: &str, start: &str, end: &str) -> Vec<String> {
    let at = text
        .find(start)
        .unwrap_or_else(|| panic!("no `{start}` in the file"));
    let rest = &text[at + start.len()..];
    let span = &rest[..rest.find(end).expect("the list's end")];
    span.split('"')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

fn read(rel: &str) -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../").to_string() + rel;
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn c_header_names_the_table_controllers() {
    let header = read("hsmc-ffi/include/hsmc.h");
    let listed = quoted_between(
        &header,
        "// Makes a flight controller for `controller` (",
        ")",
    );
    assert_eq!(listed, ControllerKind::NAMES);
}

#[test]
fn python_docstring_names_the_table_controllers() {
    let doc = read("hsmc-py/python/hsmc/_run.py");
    let listed = quoted_between(&doc, "One of ``hsmc.CONTROLLERS``: ", ".\n");
    assert_eq!(listed, ControllerKind::NAMES);
}
