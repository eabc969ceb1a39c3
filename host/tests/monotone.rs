//! The monotone scheme (`[scheme] limiter = "monotone"`) through the `tsph` command: the paper's
//! viscoplastic bars against eq. 38 (N = 0) and against a fine reference (N = 1, 2), the case-file
//! key, and its refusals. Thresholds are the acceptance figures of the shock-capturing issue; the
//! fine reference is the paper's scheme at Courant number 1 on 16 times the lattice (1585
//! particles), where it transports the elastic fronts exactly.

use crate::common;

use common::{bin, case, col, run_history, summary, tmp};

/// Runs a case with overrides; returns summary.json and the (t, sigma_L) history.
fn run(file: &str, name: &str, set: &[String]) -> (serde_json::Value, Vec<(f64, f64)>) {
    let set: Vec<&str> = set.iter().map(String::as_str).collect();
    let (summary, names, rows) = run_history(&case(file), name, &set);
    let (it, is) = (col(&names, "t"), col(&names, "sigma_L"));
    (summary, rows.iter().map(|r| (r[it], r[is])).collect())
}

/// The time step of Courant number `c` on the 100-particle paper bar (`c = 200 m/s`).
fn dt(courant: f64, particles: usize) -> String {
    format!("time.dt={:e}", courant * (1.0 / (particles - 1) as f64) / 200.0)
}

fn set(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn perzyna_n0_bar_against_eq38() {
    for (courant, l1_max) in [(0.99, 0.03), (0.37, 0.06)] {
        let mut s = set(&["scheme.limiter=monotone"]);
        s.push(dt(courant, 100));
        let (summary, _) = run("bar_perzyna_n0.toml", &format!("n0_{courant}"), &s);
        let m = &summary["metrics"]["sigma_L"];
        assert!(m["l1"].as_f64().unwrap() <= l1_max, "C = {courant}: {m}");
        assert!(m["overshoot"].as_f64().unwrap() <= 0.01 && m["undershoot"].as_f64().unwrap() <= 0.01, "C = {courant}: {m}");
    }
}

/// Relative L1 of `h` against `reference` (linear interpolation in time) and the excursions
/// beyond the reference's range, relative to its peak.
fn against(h: &[(f64, f64)], reference: &[(f64, f64)]) -> (f64, f64) {
    let at = |t: f64| {
        let k = reference.partition_point(|p| p.0 < t).clamp(1, reference.len() - 1);
        let (a, b) = (reference[k - 1], reference[k]);
        a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
    };
    let (mut num, mut den) = (0.0, 0.0);
    for &(t, y) in h {
        let r = at(t);
        num += (y - r).abs();
        den += r.abs();
    }
    let lo = reference.iter().map(|p| p.1).fold(0.0, f64::min);
    let hi = reference.iter().map(|p| p.1).fold(0.0, f64::max);
    let peak = lo.abs().max(hi.abs());
    let beyond = h.iter().map(|p| (lo - p.1).max(p.1 - hi)).fold(0.0, f64::max);
    (num / den, beyond.max(0.0) / peak)
}

#[test]
fn perzyna_n1_n2_bars_against_a_fine_reference() {
    for exponent in ["1", "2"] {
        let e = format!("material.exponent={exponent}");
        let mut fine = set(&["scheme.limiter=none", "geometry.particles=1585", &e]);
        fine.push(dt(1.0, 1585));
        let (_, reference) = run("bar_perzyna_n2.toml", &format!("fine_{exponent}"), &fine);
        for (courant, l1_max) in [(0.99, 0.03), (0.37, 0.06)] {
            let mut s = set(&["scheme.limiter=monotone", &e]);
            s.push(dt(courant, 100));
            let (_, h) = run("bar_perzyna_n2.toml", &format!("n{exponent}_{courant}"), &s);
            let (l1, beyond) = against(&h, &reference);
            assert!(l1 <= l1_max, "N = {exponent}, C = {courant}: L1 {l1}");
            assert!(beyond <= 0.01, "N = {exponent}, C = {courant}: {beyond}");
            // The paper's scheme misses both at C = 0.37: the test can tell the schemes apart.
            if courant < 0.5 {
                let mut s = set(&["scheme.limiter=none", &e]);
                s.push(dt(courant, 100));
                let (_, h) = run("bar_perzyna_n2.toml", &format!("none_n{exponent}_{courant}"), &s);
                let (l1, beyond) = against(&h, &reference);
                assert!(l1 > l1_max && beyond > 0.01, "N = {exponent}: {l1} {beyond}");
            }
        }
    }
}

#[test]
fn the_limiter_key_is_validated() {
    let bad = |sets: &[&str], needle: &str| {
        let out = tmp("bad");
        let mut c = bin();
        c.arg("run").arg(case("bar_elastic.toml")).arg("--out").arg(&out);
        for s in sets {
            c.arg("--set").arg(s);
        }
        let o = c.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(o.status.code(), Some(2), "{sets:?}: {err}");
        assert!(err.contains("scheme.limiter") && err.contains(needle), "{sets:?}: {err}");
    };
    bad(&["scheme.limiter=flat"], "valid: `none`, `monotone`");
    bad(&["scheme.limiter=monotone", "case.method=newmark", "time.dt=8e-6"], "Newmark");
    bad(&["scheme.limiter=monotone", "case.method=tg", "time.dt=1e-5"], "consistent-mass");
    // Every shipped paper case states its scheme.
    for f in ["bar_elastic.toml", "bar_perzyna_n0.toml", "bar_perzyna_n2.toml", "specimen_2d.toml"] {
        let text = std::fs::read_to_string(case(f)).unwrap();
        assert!(text.contains("[scheme]") && text.contains("limiter = \"none\""), "{f}");
    }
}

#[test]
fn a_case_without_the_key_runs_the_default() {
    // The documented default for tsph: the same history as `limiter = "default"` and `"smooth"`,
    // not `monotone`'s (the default before issue 25) nor the paper's.
    let text = std::fs::read_to_string(case("bar_elastic.toml")).unwrap();
    let start = text.find("[scheme]").unwrap();
    let end = start + text[start..].find("[kernel]").unwrap();
    let stripped = format!("{}{}", &text[..start], &text[end..]);
    let file = tmp("nokey").with_extension("toml");
    std::fs::write(&file, stripped).unwrap();
    let out = tmp("nokey_out");
    let o = bin().arg("run").arg(&file).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = summary(&out);
    for name in ["default", "smooth"] {
        let (b, _) = run("bar_elastic.toml", &format!("explicit_{name}"), &set(&[format!("scheme.limiter={name}").as_str()]));
        assert_eq!(a["checksum"], b["checksum"], "{name}");
    }
    let (m, _) = run("bar_elastic.toml", "explicit_monotone", &set(&["scheme.limiter=monotone"]));
    assert_ne!(a["checksum"], m["checksum"]);
    let (c, _) = run("bar_elastic.toml", "paper", &[]);
    assert_ne!(a["checksum"], c["checksum"]);
    let _ = std::fs::remove_file(&file);
    let _ = std::fs::remove_dir_all(&out);
}
