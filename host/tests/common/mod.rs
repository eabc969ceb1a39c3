//! Helpers shared by the host's integration tests (`mod common;` in each): the shipped cases,
//! fresh output folders, the `tsph` binary, and its CSV and JSON outputs read back.
#![allow(dead_code)] // each test crate uses some of them

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The shipped case files, `host/cases/`.
pub fn cases() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases")
}

/// The shipped case file `name`.
pub fn case(name: &str) -> PathBuf {
    cases().join(name)
}

/// A folder of the temporary directory, absent (removed if it was there), named after the test
/// file, this process and `tag`: the same `tag` gives the same folder.
#[track_caller]
pub fn tmp(tag: &str) -> PathBuf {
    // Named after the calling test file (all files are one test binary, one process: two files'
    // tags must not meet).
    let file = std::path::Path::new(std::panic::Location::caller().file());
    let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or("suite");
    let d = std::env::temp_dir().join(format!("tsph-{stem}-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A folder like [`tmp`] that no other call returns (tests run in parallel and may share tags).
#[track_caller]
pub fn fresh(tag: &str) -> PathBuf {
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    tmp(&format!("{tag}-{}", CALLS.fetch_add(1, Ordering::Relaxed)))
}

/// The `tsph` binary as a command, no arguments yet.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tsph"))
}

/// Runs `tsph` with `args` to the end.
pub fn tsph(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

/// `tsph run FILE --out OUT --quiet`, each of `set` as `--set`: the command, not yet run.
pub fn run_command(file: &Path, out: &Path, set: &[&str]) -> Command {
    let mut c = bin();
    c.arg("run").arg(file).arg("--out").arg(out).arg("--quiet");
    for s in set {
        c.arg("--set").arg(s);
    }
    c
}

/// Runs `file` with `set` into `out`, which must succeed; returns `summary.json`.
pub fn run(file: &Path, out: &Path, set: &[&str]) -> serde_json::Value {
    let o = run_command(file, out, set).output().unwrap();
    assert!(o.status.success(), "{} {set:?}: {}", file.display(), String::from_utf8_lossy(&o.stderr));
    summary(out)
}

/// Runs `file` with `set` into a folder of its own, removed afterwards; returns the summary and
/// the columns and rows of `history.csv`.
pub fn run_history(file: &Path, tag: &str, set: &[&str]) -> (serde_json::Value, Vec<String>, Vec<Vec<f64>>) {
    let out = fresh(tag);
    let s = run(file, &out, set);
    let (names, rows) = csv(&out.join("history.csv"));
    let _ = std::fs::remove_dir_all(&out);
    (s, names, rows)
}

/// `DIR/summary.json`.
pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// A CSV file of numbers as its header and rows.
pub fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (names, rows)
}

/// The index of column `name`.
pub fn col(names: &[String], name: &str) -> usize {
    names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name} in {names:?}"))
}

/// Column `name` of `rows`.
pub fn column(names: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = col(names, name);
    rows.iter().map(|r| r[k]).collect()
}

/// Column `name` of a history against its time (the first column): `(t, value)` pairs.
pub fn series(names: &[String], rows: &[Vec<f64>], name: &str) -> Vec<(f64, f64)> {
    let k = col(names, name);
    rows.iter().map(|r| (r[0], r[k])).collect()
}

/// Writes `text` as the case file `TAG.toml` of a folder of its own and returns the file.
pub fn case_text(tag: &str, text: &str) -> PathBuf {
    let dir = tmp(&format!("{tag}-case"));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join(format!("{tag}.toml"));
    std::fs::write(&f, text).unwrap();
    f
}

/// P-wave (uniaxial strain) modulus `E (1 - nu) / ((1 + nu)(1 - 2 nu))`.
pub fn p_modulus(e: f64, nu: f64) -> f64 {
    e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))
}
