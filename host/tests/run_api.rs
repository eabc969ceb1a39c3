//! The public run API ([`tsph_host::run::Run`]) used from outside the crate, with no command,
//! no output folder and no signal handler: the paper's elastic bar (`bar_elastic.toml`: L = 1 m,
//! rho = 2000 kg/m3, E = 8e7 Pa, pushed at x = 0 with v0 = 1 m/s) stepped to t = 2 ms, its
//! fields read and compared with the exact plateau of the pulse before any reflection
//! (d'Alembert): the wave speed is c = sqrt(E / rho) = 200 m/s, so the front is at c t = 0.4 m,
//! behind it v = v0 = 1 m/s and sigma = -rho c v0 = -4e5 Pa (compression; tension is positive,
//! docs/case-files.md), ahead of it the bar is at rest.

use std::path::Path;
use tsph_host::case::{self, setup};
use tsph_host::run::Run;

fn bar() -> setup::Setup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join("bar_elastic.toml");
    let loaded = case::load(&path, &[]).expect("the shipped case loads");
    setup::prepare(&loaded).expect("the shipped case is valid")
}

#[test]
fn a_run_steps_to_a_time_and_its_fields_match_the_elastic_plateau() {
    let s = bar();
    let (rho, c, v0) = (2000.0, (8.0e7f64 / 2000.0).sqrt(), 1.0);
    let plateau = -rho * c * v0;
    assert_eq!(plateau, -4.0e5);
    let (t, steps, snap, probes) = Run::open(&s, |run| {
        assert_eq!(run.steps(), 0);
        run.run_to(2.0e-3)?;
        Ok((run.time(), run.steps(), run.snapshot(), run.probes()))
    })
    .expect("the run steps");
    // 2 ms at dt = 5e-5 s: 40 steps.
    assert_eq!(steps, 40);
    assert!((t - 2.0e-3).abs() < 1e-15, "t = {t}");
    let snap = snap.expect("TSPH has particles");
    let front = c * t;
    let mut behind = 0;
    for (x, f) in snap.reference.iter().zip(&snap.fields) {
        let x = x[0];
        // Well behind the front (the scheme's ripple at the jump spans a few particles) and away
        // from the pushed end: the plateau; well ahead: rest.
        if (0.1..=front - 0.1).contains(&x) {
            behind += 1;
            assert!((f.s[0] - plateau).abs() < 0.03 * plateau.abs(), "sxx = {} Pa at x = {x} m", f.s[0]);
            assert!((f.v[0] - v0).abs() < 0.03 * v0, "vx = {} m/s at x = {x} m", f.v[0]);
        } else if x >= front + 0.1 {
            assert!(f.s[0].abs() < 1e-6 * plateau.abs(), "sxx = {} Pa ahead of the front at x = {x} m", f.s[0]);
        }
    }
    assert!(behind >= 15, "{behind} particles on the plateau");
    // The probes, in case order: sigma_L at x = L and v_mid at x = L / 2, both ahead of the front.
    assert_eq!(probes.len(), 2);
    assert!(probes.iter().all(|p| p.abs() < 1e-6), "{probes:?}");
}

#[test]
fn a_run_keeps_its_energy_and_step_counts_add_up() {
    let s = bar();
    Run::open(&s, |run| {
        run.step(10)?;
        run.step(5)?;
        assert_eq!(run.steps(), 15);
        // run_to a time already passed takes no step; past the end stops at the end.
        run.run_to(1.0e-4)?;
        assert_eq!(run.steps(), 15);
        run.run_to(1.0)?;
        assert_eq!(run.steps(), s.steps);
        assert!(run.energy().is_some(), "TSPH keeps an energy ledger");
        assert!(run.max_speed() > 0.0);
        Ok(())
    })
    .expect("the run steps");
}
