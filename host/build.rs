//! Computes the numerics fingerprint stored in checkpoints: the FNV-1a 64 hash of the solver
//! core's sources (every `.rs` file below `../src`, subfolders included, by relative path and
//! contents), of the host's problem setup (`src/case/setup.rs`), and of the versions of the numeric
//! crates the core uses (libm, nalgebra, simba, num-traits, from `Cargo.lock`). A build whose
//! fingerprint differs may compute other numbers, so its checkpoints are refused rather than
//! resumed into a result that matches neither build. The computation is in `fingerprint.rs`,
//! shared with `tests/fingerprint.rs`.

use std::path::PathBuf;

include!("fingerprint.rs");

fn main() {
    let host = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into()));
    let (h, files) = numerics_fingerprint(&host);
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
    }
    // The folders too, so that a file added anywhere below `../src` reruns the script.
    for (_, dir) in rust_folders(&host.join("..").join("src")) {
        println!("cargo:rerun-if-changed={}", dir.display());
    }
    println!("cargo:rerun-if-changed={}", host.join("fingerprint.rs").display());
    println!("cargo:rerun-if-changed={}", host.join("..").join("Cargo.lock").display());
    println!("cargo:rustc-env=TSPH_NUMERICS={h:016x}");
}
