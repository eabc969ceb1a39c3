//! The 1D bar of section 4.1 run through the `tsph` command, against the analytical solutions
//! (elastic: d'Alembert with reflections; Perzyna N = 0: eq. 38). Thresholds are the acceptance
//! figures of the project's core issue, not values read off this code's output.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tsph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tsph"))
}

fn cases() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsph-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

struct Run {
    summary: serde_json::Value,
    out: PathBuf,
}

fn run(case: &str, name: &str, set: &[&str]) -> Run {
    let out = tmp(name);
    let mut c = tsph();
    c.arg("run").arg(cases().join(case)).arg("--out").arg(&out);
    for s in set {
        c.arg("--set").arg(s);
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{case} {set:?}: {}", String::from_utf8_lossy(&o.stderr));
    let summary = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    Run { summary, out }
}

fn metric(r: &Run, probe: &str, m: &str) -> f64 {
    r.summary["metrics"][probe][m].as_f64().unwrap_or_else(|| panic!("{probe}.{m} missing: {}", r.summary))
}

#[test]
fn elastic_bar_meets_the_paper_accuracy() {
    let r = run("bar_elastic.toml", "elastic", &[]);
    assert!(metric(&r, "sigma_L", "l1") <= 0.05, "{}", r.summary);
    assert!(metric(&r, "sigma_L", "plateau") <= 0.005, "{}", r.summary);
    assert!(metric(&r, "sigma_L", "overshoot") <= 0.06, "{}", r.summary);
    assert!(metric(&r, "v_mid", "l1") <= 0.05, "{}", r.summary);
    assert_eq!(r.summary["errors"]["sigma_L"], r.summary["metrics"]["sigma_L"]["l1"]);
    for key in ["case", "method", "steps", "dt", "n_real", "n_virtual", "wall_seconds", "max_speed", "checksum"] {
        assert!(!r.summary[key].is_null(), "summary.json lacks {key}");
    }
    assert_eq!(r.summary["steps"], 240);
    assert_eq!(r.summary["n_real"], 100);
    assert_eq!(r.summary["n_virtual"], 99);
    assert_eq!(r.summary["checksum"].as_str().unwrap().len(), 16);
    // The imposed velocity is 1 m/s, so max_speed >= 1. The exact solution never exceeds it; the
    // scheme's dispersive ripples do, most where the reflected front crosses the pulse's tail and
    // two ripples add up (about 15 % here). Bounded: at most 1.5 m/s, the stability bound the 2D
    // specimen uses too.
    let vmax = r.summary["max_speed"].as_f64().unwrap();
    assert!((1.0..=1.5).contains(&vmax), "{vmax}");
    for f in ["history.csv", "sigma_L.svg", "v_mid.svg"] {
        assert!(r.out.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn perzyna_n0_bar_matches_eq38() {
    let r = run("bar_perzyna_n0.toml", "n0", &[]);
    assert!(metric(&r, "sigma_L", "l1") <= 0.06, "{}", r.summary);
    // v_mid has no analytical solution once the reflected wave is viscoplastic.
    assert!(r.summary["errors"]["v_mid"].is_null());
}

#[test]
fn perzyna_n2_bar_runs_and_stays_bounded() {
    let r = run("bar_perzyna_n2.toml", "n2", &[]);
    assert!(r.summary["errors"].as_object().unwrap().is_empty());
    // Viscoplastic relaxation only removes stress: no particle moves faster than elastically
    // (1 m/s plus the scheme's few per cent of dispersion).
    assert!(r.summary["max_speed"].as_f64().unwrap() < 1.1);
    assert_eq!(r.summary["complete"], true);
}

/// Refining the lattice (x2, x4 particles, dt scaled to keep the Courant number) reduces the error.
#[test]
fn refinement_reduces_the_error() {
    for (case, probe) in [("bar_elastic.toml", "sigma_L"), ("bar_elastic.toml", "v_mid"), ("bar_perzyna_n0.toml", "sigma_L")] {
        let mut last = f64::INFINITY;
        for (k, (n, dt)) in [(100, "5e-5"), (199, "2.5e-5"), (397, "1.25e-5")].iter().enumerate() {
            let r = run(
                case,
                &format!("refine-{case}-{probe}-{k}"),
                &[&format!("geometry.particles={n}"), &format!("time.dt={dt}")],
            );
            let e = metric(&r, probe, "l1");
            assert!(e < last, "{case} {probe}: {n} particles give L1 {e}, coarser gave {last}");
            last = e;
        }
    }
}

/// Dynamic similarity: the bar problem depends only on the number of particles, the Courant
/// number, the pulse length over the transit time `tf c / L` and the end time over `L / c`; the
/// relative error figures do not depend on the amplitude (the scheme is linear). A bar with other
/// length, modulus, density, amplitude and duration but the same dimensionless numbers must give
/// the paper case's figures to round-off.
#[test]
fn similar_bars_give_the_same_figures() {
    let paper = run("bar_elastic.toml", "similar-paper", &[]);
    let (l, e, rho): (f64, f64, f64) = (2.0, 2.0e8, 2500.0);
    let c = (e / rho).sqrt();
    let scale = (l / c) / (1.0 / 200.0); // times scale with the transit time L/c
    let set = [
        format!("geometry.length={l}"),
        format!("material.young={e:e}"),
        format!("material.density={rho}"),
        "loading.velocity=0.5".to_string(),
        format!("loading.duration={:e}", 2.5e-3 * scale),
        format!("time.dt={:e}", 5e-5 * scale),
        format!("time.end={:e}", 12e-3 * scale),
    ];
    let set: Vec<&str> = set.iter().map(String::as_str).collect();
    let r = run("bar_elastic.toml", "similar", &set);
    // (Not the plateau error: its window keeps 0.25 ms from the jumps, an absolute time that
    // does not scale with L/c.)
    for probe in ["sigma_L", "v_mid"] {
        for m in ["l1", "overshoot", "undershoot"] {
            let (a, b) = (metric(&paper, probe, m), metric(&r, probe, m));
            assert!((a - b).abs() < 1e-6, "{probe}.{m}: paper {a}, similar bar {b}");
        }
    }
}

/// Parameters and a resolution not in the paper: a longer, stiffer bar, a weaker pulse whose
/// length is not a whole number of steps, 151 particles, Courant number 0.99 as in the paper.
/// L1 figures meet the same bounds as the paper case. (Overshoot and plateau error are reported,
/// not bounded here: at a fixed Courant number below 1 the dispersive ripple of this
/// Lax-Wendroff-type scheme grows with the number of cells a front has crossed, 5.7 % after 99
/// cells, 6.8 % after 150; see docs/validation.md.)
#[test]
fn other_parameters_meet_the_l1_bounds() {
    let set = [
        "geometry.length=2.0",
        "geometry.particles=151",
        "material.young=2.0e8",
        "material.density=2500.0",
        "loading.velocity=0.5",
        "loading.duration=4.0e-3",
        // c = sqrt(2e8/2500) = 282.84 m/s, dx = 2/150 m: dx/c = 4.714e-5 s.
        "time.dt=4.667e-5",
        "time.end=16e-3",
    ];
    let r = run("bar_elastic.toml", "other", &set);
    assert!(metric(&r, "sigma_L", "l1") <= 0.05, "{}", r.summary);
    assert!(metric(&r, "v_mid", "l1") <= 0.05, "{}", r.summary);
    // Perzyna N = 0 with gamma = 0.3 1/s, H = -E/10 and a yield stress between one and two
    // incident amplitudes (Z v0 = 353553 Pa): eq. 38 applies (docs/method.md, "Conventions"; the
    // relaxation over the pulse, E gamma tf / 2 = 1.2e5 Pa, leaves the wall above yield).
    let mut p = set.to_vec();
    p.extend(["material.fluidity=0.3", "material.yield_stress=5.0e5", "material.hardening=-2.0e7"]);
    let r = run("bar_perzyna_n0.toml", "other-n0", &p);
    assert!(metric(&r, "sigma_L", "l1") <= 0.06, "{}", r.summary);
}

#[test]
fn two_runs_are_byte_identical() {
    let a = run("bar_perzyna_n2.toml", "det-a", &[]);
    let b = run("bar_perzyna_n2.toml", "det-b", &[]);
    let ha = std::fs::read(a.out.join("history.csv")).unwrap();
    let hb = std::fs::read(b.out.join("history.csv")).unwrap();
    assert_eq!(ha, hb);
    assert_eq!(a.summary["checksum"], b.summary["checksum"]);
}

/// The checksum is FNV-1a 64 over the little-endian bytes of the samples written to history.csv
/// (row by row, probe columns in order, time excluded): recomputed here from the file.
#[test]
fn checksum_matches_history_csv() {
    let r = run("bar_elastic.toml", "checksum", &[]);
    let text = std::fs::read_to_string(r.out.join("history.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,sigma_L,v_mid"));
    let mut h: u64 = 0xcbf29ce484222325;
    let mut rows = 0;
    for line in lines {
        for v in line.split(',').skip(1) {
            let x: f64 = v.parse().unwrap();
            for b in x.to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x100000001b3);
            }
        }
        rows += 1;
    }
    assert_eq!(rows, 241);
    assert_eq!(r.summary["checksum"].as_str().unwrap(), format!("{h:016x}"));
}

#[test]
fn f32_precision_runs_close_to_f64() {
    let a = run("bar_elastic.toml", "p64", &[]);
    let b = run("bar_elastic.toml", "p32", &["case.precision=f32"]);
    let ea = metric(&a, "sigma_L", "l1");
    let eb = metric(&b, "sigma_L", "l1");
    assert!((ea - eb).abs() < 1e-3, "{ea} {eb}");
    assert_eq!(b.summary["precision"], "f32");
}

fn bad(args: &[&str], case_text: Option<&str>, expect: &[&str]) {
    let out = tmp("bad");
    let mut c = tsph();
    c.arg("run");
    let file;
    if let Some(t) = case_text {
        file = out.with_extension("toml");
        std::fs::write(&file, t).unwrap();
        c.arg(&file);
    }
    c.args(args).arg("--out").arg(&out);
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.starts_with("error:"), "{err}");
    for e in expect {
        assert!(err.contains(e), "{args:?}: message lacks {e:?}: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.join("summary.json").exists(), "a bad input must not write a summary");
}

#[test]
fn bad_inputs_exit_2_naming_the_problem() {
    let base = std::fs::read_to_string(cases().join("bar_elastic.toml")).unwrap();
    let young_line = base.lines().position(|l| l.starts_with("young")).unwrap() + 1;
    bad(
        &[],
        Some(&base.replace("young = 8.0e7", "young = -8.0e7")),
        &["material.young", "positive", &format!(".toml:{young_line}:")],
    );
    bad(&[], Some(&base.replace("dt = 5.0e-5", "dt = 0.0")), &["time.dt", "positive"]);
    bad(&[], Some(&base.replace("dt = 5.0e-5", "dt = -1e-5")), &["time.dt"]);
    bad(&[], Some(&base.replace("particles = 100", "particles = 100000000")), &["geometry.particles", "between 2 and"]);
    bad(&[], Some(&base.replace("[loading]", "[loading]\nspeed = 3")), &["unknown field `speed`", "line"]);
    bad(&[], Some(&base.replace("model = \"elastic\"", "model = \"plastic\"")), &["material.model", "plastic"]);
    bad(&[], Some(&base.replace("dt = 5.0e-5", "dt = 1.0e-4")), &["time.dt", "stability limit", "allow_unstable"]);
    bad(&[], Some("this is not toml ["), &["TOML"]);
    bad(&[], Some(&base.replace("young = 8.0e7", "young = \"stiff\"")), &["young"]);
    bad(&["--set", "material.colour=red"], Some(&base), &["colour"]);
    bad(&["--set", "time=3"], Some(&base), &["section.key"]);
    bad(&["/nonexistent/case.toml"], None, &["cannot read"]);
    bad(&[], Some(&base.replace("model = \"elastic\"", "model = \"perzyna\"")), &["material.yield_stress", "required"]);
}

#[test]
fn set_accepts_bare_words_and_numbers() {
    let r = run("bar_perzyna_n0.toml", "set", &["material.model=elastic", "time.dt=2.5e-5"]);
    assert_eq!(r.summary["steps"], 480);
    // Elastic now, so v_mid has its analytical solution.
    assert!(r.summary["errors"]["v_mid"].as_f64().is_some());
}

#[test]
fn help_explains_the_options() {
    let o = tsph().arg("run").arg("--help").output().unwrap();
    let h = String::from_utf8_lossy(&o.stdout);
    for w in ["--out", "--set", "history.csv", "summary.json"] {
        assert!(h.contains(w), "run --help lacks {w}");
    }
    let o = tsph().arg("--help").output().unwrap();
    assert!(String::from_utf8_lossy(&o.stdout).contains("Exit codes"));
}
