//! Fuzz target: arbitrary bytes as a case file and `--set` overrides, through the parser, the
//! validation and up to 20 steps of the core. Any panic is a bug: bad input must give an error, a
//! run a finite result. Built with overflow checks and debug assertions (fuzz/Cargo.toml).
//!
//! Input format: the case text, optionally followed by a line `%%` and one `--set` override
//! (`section.key=value`) per line, so that the fuzzer mutates overrides as well as the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tsph_host::{case::file as case, case::setup, run};

fuzz_target!(|data: &[u8]| {
    let Ok(input) = std::str::from_utf8(data) else { return };
    let (text, overrides) = match input.split_once("\n%%\n") {
        Some((t, o)) => (t, o.lines().map(str::to_string).collect::<Vec<_>>()),
        None => (input, Vec::new()),
    };
    let Ok(l) = case::parse("fuzz.toml".into(), text.into(), &overrides) else { return };
    // Messages are part of the contract too: displaying one must not panic.
    let s = match setup::prepare(&l) {
        Ok(s) => s,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let (n, v) = s.geometry.counts_for(&s.method);
    // Keep each execution short: the validation admits lattices of up to a million particles.
    if n + v <= 20_000 {
        match run::smoke(&s, 20) {
            Ok(vmax) => assert!(vmax.is_finite(), "finite result"),
            Err(run::RunError::Numerical(m)) => assert!(!m.contains("not caught"), "{m}"),
            Err(_) => {}
        }
    }
});
