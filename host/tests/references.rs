//! Probe references from the case file (`[[probe]] reference = { value, shift, end, time }`):
//! the run compares the probe with `value f(t - shift)` and reports it in `summary.json`. Each
//! test computes its exact answer here from the physics (d'Alembert) and checks that the run's
//! figures are those of that answer.

use std::path::{Path, PathBuf};
use std::process::Command;
use tsph_host::outputs::analytic::ElasticBar;
use tsph_host::outputs::metrics::compare;

fn case(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name)
}

/// Runs the case `text`; returns the exit code, stderr, the summary and the history (t, columns).
fn run_text(tag: &str, text: &str) -> (i32, String, serde_json::Value, Vec<String>, Vec<Vec<f64>>) {
    let dir = std::env::temp_dir().join(format!("tsph-ref-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{tag}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_tsph")).arg("run").arg(&file).arg("--out").arg(&out).output().unwrap();
    let code = o.status.code().unwrap_or(-1);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let (mut s, mut names, mut rows) = (serde_json::Value::Null, Vec::new(), Vec::new());
    if code == 0 {
        s = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        let text = std::fs::read_to_string(out.join("history.csv")).unwrap();
        let mut lines = text.lines();
        names = lines.next().unwrap().split(',').map(String::from).collect();
        rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
        let svg = std::fs::read_to_string(out.join(format!("{}.svg", names[1]))).unwrap();
        assert!(svg.contains("analytical"), "the probe's plot has no reference curve");
    }
    let _ = std::fs::remove_dir_all(&dir);
    (code, err, s, names, rows)
}

fn column(names: &[String], rows: &[Vec<f64>], name: &str) -> Vec<(f64, f64)> {
    let k = names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(|r| (r[0], r[k])).collect()
}

/// `plane_wave_2d.toml` with a `pulse` reference on the bottom stress: the P wave (modulus
/// `M = E (1 - nu) / ((1 + nu)(1 - 2 nu))`) doubles at the fixed bottom, `syy = -2 rho c_p v0`
/// from `H / c_p` for the 2 ms of the push; the next arrival is at `3 H / c_p`, after the end.
#[test]
fn a_pulse_reference_is_the_plane_wave_at_the_fixed_bottom() {
    let (rho, e, nu, h, v0) = (2000.0f64, 8e7, 0.3, 1.0, 1.0);
    let m = e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let (c, z) = ((m / rho).sqrt(), (rho * m).sqrt());
    let value = -2.0 * z * v0;
    let shift = h / c;
    let text = std::fs::read_to_string(case("plane_wave_2d.toml")).unwrap();
    let probe = "name = \"syy_bottom\"     # Pa, tension positive\nfield = \"syy\"\nx = 0.25\ny = 0.0\n";
    assert!(text.contains(probe));
    let text = text.replace(
        probe,
        &format!("{probe}reference = {{ value = {value:e}, shift = {shift:e}, time = {{ shape = \"pulse\", duration = 2.0e-3 }} }}\n"),
    );
    let (code, err, s, names, rows) = run_text("pw", &text);
    assert_eq!(code, 0, "{err}");
    assert_eq!(s["metrics"]["syy_bottom"]["reference"], "the probe's reference in the case file");
    let l1 = s["errors"]["syy_bottom"].as_f64().unwrap();
    // The same comparison against the 1D bar's d'Alembert solution (tests/boundaries.rs).
    let bar = ElasticBar { length: h, density: rho, young: m, v0, duration: 2e-3 };
    let own = compare(&column(&names, &rows, "syy_bottom"), f64::INFINITY, |t| bar.stress(h, t)).unwrap();
    println!("plane wave, syy at the bottom against its pulse reference: L1 {l1:.4} (d'Alembert: {:.4})", own.l1);
    assert!((l1 - own.l1).abs() < 1e-6 * own.l1, "{l1} vs {}", own.l1);
    assert!((s["metrics"]["syy_bottom"]["peak"].as_f64().unwrap() + value).abs() < 1e-9 * z);
    assert!(l1 < 0.15, "{l1}");
    // Probes without a reference have none.
    assert!(s["errors"].get("vy_mid").is_none());
}

/// A bar loaded by a Ricker pressure at `x = 0` with an absorbing far end: the stress at `x` is
/// the load delayed by `x / c` (1D: no dispersion of the exact wave, no reflection). The
/// reference uses `shift` and the `ricker` shape, and `end` cuts the window.
#[test]
fn a_ricker_reference_with_a_shift_is_the_travelling_wavelet() {
    let (rho, e, x, p0, f, delay) = (2000.0f64, 8e7, 0.5, 1e5, 500.0, 3e-3);
    let c = (e / rho).sqrt();
    let text = format!(
        "[case]\nkind = \"bar1d\"\n[geometry]\nlength = 1.0\nparticles = 100\n\
         [material]\ndensity = {rho:e}\nyoung = {e:e}\nmodel = \"elastic\"\n\
         [[boundary]]\nface = \"x-\"\ntype = \"traction\"\nnormal = {:e}\ntime = {{ shape = \"ricker\", frequency = {f:e}, delay = {delay:e} }}\n\
         [[boundary]]\nface = \"x+\"\ntype = \"absorbing\"\n\
         [time]\ndt = 2.5e-5\nend = 10.0e-3\n\
         [[probe]]\nname = \"sigma_mid\"\nfield = \"sigma\"\nx = {x:e}\n\
         reference = {{ value = {:e}, shift = {:e}, end = 8.0e-3, time = {{ shape = \"ricker\", frequency = {f:e}, delay = {delay:e} }} }}\n",
        -p0,
        -p0,
        x / c
    );
    let (code, err, s, names, rows) = run_text("ricker", &text);
    assert_eq!(code, 0, "{err}");
    let l1 = s["errors"]["sigma_mid"].as_f64().unwrap();
    let window = s["metrics"]["sigma_mid"]["window"].as_array().unwrap();
    assert!((window[1].as_f64().unwrap() - 8e-3).abs() < 1e-9, "{window:?}");
    let ricker = |t: f64| {
        let a = (std::f64::consts::PI * f * (t - delay)).powi(2);
        (1.0 - 2.0 * a) * (-a).exp()
    };
    let own = compare(&column(&names, &rows, "sigma_mid"), 8e-3, |t| if t < x / c { 0.0 } else { -p0 * ricker(t - x / c) }).unwrap();
    println!("Ricker wavelet at x = 0.5 m against its shifted reference: L1 {l1:.4} (own: {:.4})", own.l1);
    assert!((l1 - own.l1).abs() < 1e-9, "{l1} vs {}", own.l1);
    // 500 Hz on a 1 m bar of 100 particles: 40 particles per wavelength.
    assert!(l1 < 0.1, "{l1}");
}

#[test]
fn bad_references_are_clear_errors() {
    let base = std::fs::read_to_string(case("bar_absorbing.toml")).unwrap();
    let probe = "name = \"sigma_mid\"      # Pa: the incident pulse at 2.5-3.5 ms, a reflection would come at 7.5 ms\nfield = \"sigma\"\nx = 0.5\n";
    assert!(base.contains(probe));
    for (tag, reference, expect) in [
        ("shift", "{ value = 1.0, shift = -1.0 }", "`shift` must be zero or positive"),
        ("end", "{ value = 1.0, shift = 2e-3, end = 1e-3 }", "`end` must be a time after `shift`"),
        ("value", "{ value = nan }", "`value` must be a finite number"),
        ("shape", "{ value = 1.0, time = { shape = \"gauss\" } }", "valid shapes"),
        ("ricker", "{ value = 1.0, time = { shape = \"ricker\", frequency = 0.0, delay = 0.0 } }", "`frequency` must be positive"),
        ("key", "{ value = 1.0, delay = 1.0 }", "unknown field `delay`"),
        ("missing", "{ shift = 1.0 }", "missing field `value`"),
    ] {
        let text = base.replace(probe, &format!("{probe}reference = {reference}\n"));
        let (code, err, ..) = run_text(tag, &text);
        println!("{tag}: {}", err.trim());
        assert_eq!(code, 2, "{tag}: {err}");
        assert!(err.contains(expect), "{tag}: {err}");
        if !matches!(tag, "key" | "missing") {
            assert!(err.contains("`probe.reference` (entry 1 of [[probe]])"), "{tag}: {err}");
            // The line of the `reference` key: the probe's fourth line after `[[probe]]`.
            let line = text.lines().position(|l| l.starts_with("reference")).unwrap() + 1;
            assert!(err.contains(&format!(".toml:{line}:")), "{tag}: {err}");
        }
    }
}
