//! Computes the numerics fingerprint stored in checkpoints: the FNV-1a 64 hash of the solver
//! core's sources (`../src/*.rs`), of the host's problem setup (`src/case/setup.rs`), and of the
//! versions of the numeric crates the core uses (libm, nalgebra, simba, num-traits, from
//! `Cargo.lock`). A build whose fingerprint differs may compute other numbers, so its checkpoints
//! are refused rather than resumed into a result that matches neither build.

use std::path::PathBuf;

fn fnv(h: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *h ^= b as u64;
        *h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

fn main() {
    let host = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into()));
    let core = host.join("..").join("src");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&core)
        .map(|rd| rd.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "rs")).collect())
        .unwrap_or_default();
    files.sort();
    files.push(host.join("src").join("case").join("setup.rs"));
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
        fnv(&mut h, f.file_name().map(|n| n.as_encoded_bytes()).unwrap_or_default());
        fnv(&mut h, &std::fs::read(f).unwrap_or_default());
    }
    println!("cargo:rerun-if-changed={}", core.display());
    let lock = host.join("..").join("Cargo.lock");
    println!("cargo:rerun-if-changed={}", lock.display());
    let text = std::fs::read_to_string(&lock).unwrap_or_default();
    let mut name = "";
    for line in text.lines() {
        if let Some(n) = line.strip_prefix("name = ") {
            name = n;
        } else if let Some(v) = line.strip_prefix("version = ") {
            if ["\"libm\"", "\"nalgebra\"", "\"simba\"", "\"num-traits\""].contains(&name) {
                fnv(&mut h, name.as_bytes());
                fnv(&mut h, v.as_bytes());
            }
        }
    }
    println!("cargo:rustc-env=TSPH_NUMERICS={h:016x}");
}
