//! The Taylor-Galerkin and Newmark baselines through the `tsph` command, and `tsph paper`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn cases() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsph-base-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(case: &str, name: &str, set: &[String]) -> serde_json::Value {
    let out = tmp(name);
    let mut c = Command::new(env!("CARGO_BIN_EXE_tsph"));
    c.arg("run").arg(cases().join(case)).arg("--out").arg(&out);
    for s in set {
        c.arg("--set").arg(s);
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{case} {set:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

fn l1(s: &serde_json::Value) -> f64 {
    s["errors"]["sigma_L"].as_f64().unwrap_or_else(|| panic!("no L1 in {s}"))
}

/// Every method converges: the L1 error of sigma(L, t) falls when the lattice is refined (dx
/// halved twice) with the Courant number kept (dt halved), for the elastic bar and for Perzyna
/// N = 0 (against eq. 38).
#[test]
fn all_methods_converge_under_refinement() {
    let methods: [(&str, &[&str], f64); 3] = [
        ("tsph", &[], 5e-5),
        ("tg", &["case.method=tg"], 1e-5),
        ("newmark", &["case.method=newmark"], 8e-6),
    ];
    for case in ["bar_elastic.toml", "bar_perzyna_n0.toml"] {
        for (m, extra, dt0) in methods {
            let mut last = f64::INFINITY;
            for (k, n) in [100usize, 199, 397].iter().enumerate() {
                let mut set: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
                set.push(format!("geometry.particles={n}"));
                set.push(format!("time.dt={:e}", dt0 / (1 << k) as f64));
                let e = l1(&run(case, &format!("conv-{case}-{m}-{n}"), &set));
                assert!(e < last, "{case} {m}: {n} particles give L1 {e}, coarser {last}");
                last = e;
            }
        }
    }
}

#[test]
fn tg_forms_a_band_on_the_specimen() {
    let s = run("specimen_2d.toml", "tg-specimen", &["case.method=tg".into(), "time.dt=2e-5".into()]);
    let b = &s["band"];
    assert_eq!(s["method"], "tg");
    assert_eq!(s["n_virtual"], 1600, "two triangles per cell");
    assert!(b["evp_max_from_a_spacings"].as_f64().unwrap() <= 2.0, "{b}");
    let angle = b["angle_deg"].as_f64().unwrap();
    assert!((30.0..=60.0).contains(&angle), "{b}");
    assert!(b["contrast"].as_f64().unwrap() > 1.0, "{b}");
    assert!(s["jacobi_iterations_max"].as_u64().unwrap() >= 1);
}

fn bad(case: &str, set: &[&str], expect: &str) {
    let out = tmp("bad");
    let mut c = Command::new(env!("CARGO_BIN_EXE_tsph"));
    c.arg("run").arg(cases().join(case)).arg("--out").arg(&out);
    for s in set {
        c.arg("--set").arg(s);
    }
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{set:?}: {err}");
    assert!(err.starts_with("error:") && err.contains(expect), "{set:?}: {err}");
}

#[test]
fn method_errors_are_clear() {
    bad("specimen_2d.toml", &["case.method=newmark"], "exists for `bar1d` only");
    bad("bar_elastic.toml", &["case.method=fdm"], "valid methods: `tsph`, `tg`, `newmark`");
    bad("bar_elastic.toml", &["fem.mass=lumped"], "[fem] is used only by");
    bad("bar_elastic.toml", &["case.method=tg", "fem.mass=heavy"], "fem.mass");
    // Consistent-mass TG is stable up to C = 1/sqrt(3): dt = 3e-5 s is C = 0.594 on the paper's bar.
    bad("bar_elastic.toml", &["case.method=tg", "time.dt=3e-5"], "stability limit of `tg`");
}

/// `tsph paper` writes the figures and a report with one row per figure.
#[test]
fn paper_writes_its_report_and_figures() {
    let out = tmp("paper");
    let o = Command::new(env!("CARGO_BIN_EXE_tsph"))
        .arg("paper")
        .arg("--out")
        .arg(&out)
        .arg("--cases")
        .arg(cases())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("work-precision"), "progress is printed");
    let rep = std::fs::read_to_string(out.join("report.md")).unwrap();
    for n in [3, 4, 5, 6, 7, 8, 9, 10] {
        let f = format!("fig{n:02}.svg");
        assert!(rep.contains(&format!("[{n}]({f})")), "report lacks Fig. {n}");
        assert!(out.join(&f).is_file(), "{f} missing");
    }
    for f in ["fig13.svg", "fig14.svg", "fig15.svg", "fig16.svg", "fig17.svg", "work_precision.svg", "courant_sweep.svg"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    for s in ["Work-precision", "Courant-number sweep", "efficiency claim", "band angle"] {
        assert!(rep.contains(s), "report lacks {s}");
    }
}
