//! The shipped viscoplastic cases as the host reads them (`host/cases/*.toml`): the equivalent
//! viscoplastic strain `evp` is non-negative and non-decreasing at every real particle, after
//! every step. Expected value: its definition, `evp(t) = int_0^t gamma <phi> dt` with
//! `gamma <phi> >= 0` (eq. 4-6). (Before this was enforced the specimen ended with
//! `evp = -1.75e-4` at four bottom particles.) The core's `tests/evp.rs` does the same for every
//! method and for f32.

use std::path::Path;
use tsph::{Solver, Workspace};
use tsph_host::case::{self, setup};

fn shipped(name: &str) -> setup::Setup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name);
    setup::prepare(&case::load(&path, &[]).unwrap()).unwrap()
}

/// Runs the case's steps, checking every real particle after each; returns the largest `evp`.
fn check<const D: usize, const N: usize, const E: usize>(name: &str) -> f64 {
    let s = shipped(name);
    let mut ws = Workspace::<f64, D, N, E>::boxed();
    let mut solver = Solver::new(s.problem::<f64, D>().unwrap(), &mut ws).unwrap();
    let mut prev = vec![0.0; solver.real().len()];
    let mut top = 0.0f64;
    for n in 1..=s.steps {
        solver.step().unwrap();
        for (i, (f, old)) in solver.real().iter().zip(prev.iter_mut()).enumerate() {
            assert!(f.evp >= 0.0, "{name}: evp = {:e} < 0 at particle {i} after step {n}", f.evp);
            assert!(f.evp >= *old, "{name}: evp fell from {:e} to {:e} at particle {i} in step {n}", *old, f.evp);
            *old = f.evp;
            top = top.max(f.evp);
        }
    }
    top
}

#[test]
fn shipped_specimen_evp_never_decreases() {
    let s = shipped("specimen_2d.toml");
    assert_eq!((s.steps, s.geometry.counts().0), (250, 861), "the shipped specimen");
    // It yields: the band's peak is about 0.156 (docs/validation.md).
    assert!(check::<2, 1024, 8192>("specimen_2d.toml") > 0.1);
}

#[test]
fn shipped_perzyna_bars_evp_never_decrease() {
    for name in ["bar_perzyna_n0.toml", "bar_perzyna_n2.toml"] {
        // Both yield: the 1 m/s push makes a 4e5 Pa wave (rho c v0 = 2000 * 200 * 1), which
        // doubles to 8e5 Pa at the fixed end, twice the yield stress of 4e5 Pa.
        assert!(check::<1, 128, 512>(name) > 1e-3, "{name} yields");
    }
}
