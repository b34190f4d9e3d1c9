//! Generates the C header from the `extern "C"` functions (cbindgen) into
//! OUT_DIR; a test checks that the checked-in include/hsmc.h is the same.

fn main() {
    let crate_dir = std::env::var("CARGO_MANIFEST_DIR").unwrap();
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("hsmc.h");
    // The firmware's part of the interface is hsmc-chip's (no std).
    let firmware = format!("{crate_dir}/../hsmc-chip/src/c_api.rs");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed={firmware}");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    let config = cbindgen::Config::from_file(format!("{crate_dir}/cbindgen.toml")).unwrap();
    cbindgen::Builder::new()
        .with_crate(&crate_dir)
        .with_src(firmware)
        .with_config(config)
        .generate()
        .expect("cbindgen: the header")
        .write_to_file(out);
    println!(
        "cargo:rustc-env=HSMC_TARGET={}",
        std::env::var("TARGET").unwrap()
    );
}
