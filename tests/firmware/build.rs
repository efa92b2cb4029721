//! Two things the firmware needs from the build:
//!
//! - The memory map of the board that the target runs on, where
//!   cortex-m-rt's `link.x` looks for `memory.x`: the M4F build is for
//!   QEMU's mps2-an386, the M33 build for its mps2-an505, the M0 build for
//!   its microbit.
//! - The fingerprint of the sources it renders with (`src/source_hash.rs`),
//!   as `SPHERECAST_SOURCE_HASH`: the firmware prints it, and the host test
//!   rejects output whose fingerprint is not that of the sources it sees.

use std::path::{Path, PathBuf};
use std::{env, fs};

#[path = "src/source_hash.rs"]
mod source_hash;

fn main() {
    let target = env::var("TARGET").unwrap_or_default();
    let board = if target.starts_with("thumbv6m") {
        "microbit"
    } else if target.starts_with("thumbv8m.main") {
        "mps2-an505"
    } else {
        "mps2-an386"
    };
    let source = format!("memory/{board}.x");
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    fs::copy(&source, out.join("memory.x")).expect("copy the board's memory map");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed={source}");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/source_hash.rs");

    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let root = manifest.join("../..");
    let hash = source_hash::source_hash(&root).expect("read the core's sources");
    println!("cargo:rustc-env=SPHERECAST_SOURCE_HASH={hash}");
    // Rerun whenever a hashed file changes (a directory is scanned whole),
    // or a new file appears under core/src.
    for input in [
        "core/src",
        "core/Cargo.toml",
        "tests/firmware/src/scenes.rs",
    ] {
        println!(
            "cargo:rerun-if-changed={}",
            Path::new(&root).join(input).display()
        );
    }
}
