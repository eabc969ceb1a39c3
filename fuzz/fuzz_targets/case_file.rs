//! Fuzz target: arbitrary bytes as a case file, through the parser, the validation and up to 20
//! steps of the core. Any panic is a bug: bad input must give an error, a run a finite result.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tsph_host::{case, run, setup};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(l) = case::parse("fuzz.toml".into(), text.into(), &[]) else { return };
    let Ok(s) = setup::prepare(&l) else { return };
    let (n, v) = s.geometry.counts_for(&s.method);
    // Keep each execution short: the validation admits lattices of up to a million particles.
    if n + v <= 20_000 {
        let _ = run::smoke(&s, 20);
    }
});
