//! Compiles tests/c/closed_loop.c with the system C compiler (found by the
//! `cc` crate), links it to this crate's shared library and runs it: a
//! closed loop from C against the simulator's plant, and bad input.

use std::path::PathBuf;
use std::process::Command;

#[test]
fn header_is_current() {
    let generated = std::fs::read_to_string(concat!(env!("OUT_DIR"), "/hsmc.h")).unwrap();
    let checked_in =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/include/hsmc.h"))
            .unwrap_or_default();
    assert!(
        generated == checked_in,
        "include/hsmc.h is stale: cp {}/hsmc.h crates/hsmc-ffi/include/",
        env!("OUT_DIR")
    );
}

#[test]
fn c_program_flies_the_plant() {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    // `cargo test` leaves the library next to this test in target/<profile>/deps
    // (`cargo build` also copies it up to target/<profile>).
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap().to_path_buf();
    let lib_dir = [deps.clone(), deps.parent().unwrap().to_path_buf()]
        .into_iter()
        .find(|d| d.join("libhsmc_ffi.so").exists())
        .unwrap_or_else(|| panic!("libhsmc_ffi.so not in {} or its parent", deps.display()));
    let out = std::env::temp_dir().join(format!("hsmc-c-closed-loop-{}", std::process::id()));
    let compiler = cc::Build::new()
        .target(env!("HSMC_TARGET"))
        .host(env!("HSMC_TARGET"))
        .opt_level(2)
        .cargo_metadata(false)
        .get_compiler();
    let mut cmd = compiler.to_command();
    cmd.arg("-std=c99")
        .arg("-Wall")
        .arg("-Werror")
        .arg(manifest.join("tests/c/closed_loop.c"))
        .arg("-I")
        .arg(concat!(env!("OUT_DIR")))
        .arg("-L")
        .arg(&lib_dir)
        .arg(format!("-Wl,-rpath,{}", lib_dir.display()))
        .arg("-lhsmc_ffi")
        .arg("-lm")
        .arg("-o")
        .arg(&out);
    let o = cmd.output().expect("the C compiler runs");
    assert!(
        o.status.success(),
        "C compile: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    // Cargo's LD_LIBRARY_PATH also names target/<profile>, where a build
    // with other features may have left another libhsmc_ffi.so: the loader
    // would take it before the rpath.
    let run = Command::new(&out)
        .env("LD_LIBRARY_PATH", &lib_dir)
        .output()
        .unwrap();
    let _ = std::fs::remove_file(&out);
    eprintln!("{}", String::from_utf8_lossy(&run.stdout));
    assert!(
        run.status.success(),
        "C test: {}",
        String::from_utf8_lossy(&run.stderr)
    );
}
