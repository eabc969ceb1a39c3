//! Reliability: checkpoint and restart (byte-identical outputs after a kill), refused checkpoints,
//! numerical failures that keep what was computed, and a battery of bad inputs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cases() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsph-rel-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn tsph(args: &[&str], env: Option<(&str, &str)>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tsph"));
    c.args(args);
    if let Some((k, v)) = env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn run_args<'a>(case: &'a str, out: &'a str, set: &'a [&'a str]) -> Vec<&'a str> {
    let mut a = vec!["run", case, "--out", out];
    for s in set {
        a.push("--set");
        a.push(s);
    }
    a
}

/// Kills (abort: no cleanup, no flush, as `kill -9`) a checkpointed run after `kill_at` steps,
/// resumes it, and compares every output file that an uninterrupted run writes byte for byte
/// (summary.json aside: it holds the wall time).
fn kill_and_resume(case: &str, set: &[&str], every: &str, kill_at: u64, name: &str) {
    let case = cases().join(case);
    let case = case.to_str().unwrap();
    let full = tmp(&format!("{name}-full"));
    let o = tsph(&run_args(case, full.to_str().unwrap(), set), None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cut = tmp(&format!("{name}-cut-{kill_at}"));
    let mut a = run_args(case, cut.to_str().unwrap(), set);
    a.extend(["--checkpoint-every", every]);
    let k = kill_at.to_string();
    let o = tsph(&a, Some(("TSPH_TEST_ABORT_AFTER_STEP", &k)));
    assert!(!o.status.success(), "the run should have been killed at step {kill_at}");
    assert!(!cut.join("history.csv").exists(), "a killed run must not leave a complete-looking history.csv");
    let o = tsph(&["resume", cut.to_str().unwrap()], None);
    assert!(o.status.success(), "resume: {}", String::from_utf8_lossy(&o.stderr));
    let mut files = vec![PathBuf::from("history.csv")];
    // energy.csv too: the checkpoint carries the energy ledger, so the resumed run's balance is
    // the uninterrupted run's, row for row.
    for f in ["fields.csv", "energy.csv"] {
        if full.join(f).exists() {
            files.push(f.into());
        }
    }
    if let Ok(rd) = std::fs::read_dir(full.join("vtu")) {
        for e in rd {
            files.push(Path::new("vtu").join(e.unwrap().file_name()));
        }
    }
    for f in &files {
        let (a, b) = (std::fs::read(full.join(f)).unwrap(), std::fs::read(cut.join(f)).unwrap_or_default());
        assert!(a == b, "{name}: {} differs after a kill at step {kill_at}", f.display());
    }
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(cut.join("summary.json")).unwrap()).unwrap();
    let f: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(full.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["checksum"], f["checksum"]);
    assert_eq!(s["energy_balance_error"], f["energy_balance_error"]);
    assert_eq!(s["max_speed"], f["max_speed"]);
    assert_eq!(s["complete"], true);
}

#[test]
fn killed_runs_resume_byte_identical() {
    for k in [1, 30, 123, 239] {
        kill_and_resume("bar_perzyna_n2.toml", &[], "17", k, "bar");
    }
    for k in [45, 190] {
        kill_and_resume("specimen_2d.toml", &[], "40", k, "spec");
    }
    kill_and_resume("bar_perzyna_n0.toml", &["case.method=newmark", "time.dt=8e-6"], "100", 777, "newmark");
    kill_and_resume("bar_perzyna_n0.toml", &["case.method=tg", "time.dt=8e-6"], "50", 333, "tg");
    kill_and_resume("bar_elastic.toml", &["case.precision=f32"], "10", 55, "f32");
}

/// A real SIGKILL at whatever step the run has reached once its first checkpoint exists.
#[test]
fn sigkill_then_resume() {
    let case = cases().join("specimen_2d.toml");
    let set = ["geometry.nx=61", "geometry.ny=121", "time.dt=1.333e-5"];
    let full = tmp("sigkill-full");
    let o = tsph(&run_args(case.to_str().unwrap(), full.to_str().unwrap(), &set), None);
    assert!(o.status.success());
    let cut = tmp("sigkill-cut");
    let mut a = run_args(case.to_str().unwrap(), cut.to_str().unwrap(), &set);
    a.extend(["--checkpoint-every", "25"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_tsph")).args(&a).spawn().unwrap();
    let t0 = std::time::Instant::now();
    while !cut.join("checkpoint.bin").exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let o = tsph(&["resume", cut.to_str().unwrap()], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["history.csv", "fields.csv", "energy.csv"] {
        assert!(std::fs::read(full.join(f)).unwrap() == std::fs::read(cut.join(f)).unwrap(), "{f} differs");
    }
}

#[test]
fn corrupted_or_missing_checkpoints_are_refused() {
    let case = cases().join("bar_elastic.toml");
    let dir = tmp("corrupt");
    let mut a = run_args(case.to_str().unwrap(), dir.to_str().unwrap(), &[]);
    a.extend(["--checkpoint-every", "50"]);
    let o = tsph(&a, Some(("TSPH_TEST_ABORT_AFTER_STEP", "120")));
    assert!(!o.status.success());
    let p = dir.join("checkpoint.bin");
    let good = std::fs::read(&p).unwrap();
    for (what, bytes, expect) in [
        ("flipped byte", { let mut b = good.clone(); let i = b.len() / 2; b[i] ^= 1; b }, "corrupted"),
        ("truncated", good[..good.len() - 9].to_vec(), "bytes"),
        ("not a checkpoint", b"hello world, this is not a checkpoint file".to_vec(), "magic"),
        ("other version", { let mut b = good.clone(); b[8] = 99; b }, "version"),
    ] {
        std::fs::write(&p, &bytes).unwrap();
        let o = tsph(&["resume", dir.to_str().unwrap()], None);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert!(err.starts_with("error:") && err.contains(expect), "{what}: {err}");
    }
    std::fs::remove_file(&p).unwrap();
    let o = tsph(&["resume", dir.to_str().unwrap()], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read the checkpoint"));
}

/// A yield stress softened to zero (no residual strength) stops the run: exit 1, a message with
/// the step, time and particle, history.csv up to the last good step, and a summary that says
/// the run is incomplete and why.
#[test]
fn numerical_failure_keeps_what_was_computed() {
    let case = cases().join("specimen_2d.toml");
    let dir = tmp("fail");
    let o = tsph(&run_args(case.to_str().unwrap(), dir.to_str().unwrap(), &["material.residual_yield=0"]), None);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    for w in ["yield stress softened to zero", "particle", "step", "t = "] {
        assert!(err.contains(w), "{err}");
    }
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["complete"], false);
    assert!(s["failure"].as_str().unwrap().contains("softened to zero"));
    let steps = s["steps"].as_u64().unwrap();
    let rows = std::fs::read_to_string(dir.join("history.csv")).unwrap().lines().count() as u64;
    assert_eq!(rows, steps + 2, "header, t = 0 and one row per good step");
    assert!(!dir.join("fields.csv").exists(), "no end-of-run fields for a run that did not end");
    // A blow-up (Courant number 1.5, allowed on purpose) names the field too.
    let dir = tmp("blowup");
    let bar = cases().join("bar_elastic.toml");
    let o = tsph(
        &run_args(bar.to_str().unwrap(), dir.to_str().unwrap(), &["time.dt=7.6e-5", "time.allow_unstable=true", "time.end=2.0"]),
        None,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    // Since issue 16 the blow-up guard stops it before any value is non-finite.
    assert!((err.contains("non-finite") && err.contains("particle")) || err.contains("blow-up"), "{err}");
    let h = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert!(!h.contains("NaN") && !h.contains("inf"), "no NaN written to disk");
}

fn bad(case_text: &str, set: &[&str], expect: &[&str]) {
    let dir = tmp("badin");
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("case.toml");
    std::fs::write(&f, case_text).unwrap();
    let out = dir.join("out");
    let o = tsph(&run_args(f.to_str().unwrap(), out.to_str().unwrap(), set), None);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{set:?} {expect:?}: {err}");
    assert!(err.starts_with("error:"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for e in expect {
        assert!(err.contains(e), "message lacks {e:?}: {err}");
    }
    assert!(!out.join("summary.json").exists());
}

#[test]
fn a_battery_of_bad_inputs_exits_2() {
    let bar = std::fs::read_to_string(cases().join("bar_perzyna_n0.toml")).unwrap();
    let spec = std::fs::read_to_string(cases().join("specimen_2d.toml")).unwrap();
    let r = |from: &str, to: &str| bar.replace(from, to);
    bad("[case\nkind = 1", &[], &["TOML parse error"]);
    bad(&r("particles = 100", "particles = \"many\""), &[], &["particles"]);
    bad(&r("particles = 100", "particles = 1"), &[], &["geometry.particles", "between 2"]);
    bad(&r("particles = 100", "particles = 99999999999"), &[], &["geometry.particles"]);
    bad(&r("density = 2000.0", "density = 0.0"), &[], &["material.density", "positive"]);
    bad(&r("young = 8.0e7", "young = nan"), &[], &["material.young"]);
    bad(&r("young = 8.0e7", "young = inf"), &[], &["material.young"]);
    bad(&r("yield_stress = 4.0e5", "yield_stress = 0.0"), &[], &["material.yield_stress", "positive"]);
    bad(&r("fluidity = 1.0", "fluidity = -1.0"), &[], &["material.fluidity"]);
    bad(&r("exponent = 0.0", "exponent = -2.0"), &[], &["material.exponent"]);
    bad(&r("hardening = -8.0e6", "hardening = \"soft\""), &[], &["hardening"]);
    bad(&r("end = 12.0e-3", "end = 0.0"), &[], &["time.end", "positive"]);
    bad(&r("end = 12.0e-3", "end = 1.0e9"), &[], &["time.end", "steps"]);
    bad(&r("dt = 5.0e-5", "dt = 6.0e-5"), &[], &["time.dt", "stability limit", "5.050505e-5"]);
    bad(&r("duration = 2.5e-3", "duration = -1.0"), &[], &["loading.duration"]);
    bad(&r("length = 1.0", "length = -1.0"), &[], &["geometry.length"]);
    bad(&r("[kernel]", "[kernel]\nsmoothing = 2"), &[], &["unknown field `smoothing`"]);
    bad(&r("[time]", "[time]\nstep = 2"), &[], &["unknown field `step`"]);
    bad(&(bar.clone() + "\n[extra]\nx = 1\n"), &[], &["unknown field `extra`"]);
    bad(&r("h_over_dx = 0.6", "h_over_dx = 0.3"), &[], &["kernel.h_over_dx"]);
    bad(&r("kind = \"bar1d\"", "kind = \"bar3d\""), &[], &["case.kind", "bar3d"]);
    bad(&r("[material]", "[material]\npoisson = 0.3"), &[], &["material.poisson", "not used"]);
    bad(&(bar.clone() + "\n[[probe]]\nname = \"p\"\nfield = \"vz\"\nx = 0.5\n"), &[], &["probe.field", "vz"]);
    bad(&(bar.clone() + "\n[[probe]]\nname = \"q\"\nfield = \"v\"\nx = 5.0\n"), &[], &["outside the body"]);
    bad(&(bar.clone() + "\n[[probe]]\nname = \"sigma_L\"\n"), &[], &["used twice"]);
    bad(&bar, &["material.young=-5"], &["--set material.young", "positive"]);
    bad(&bar, &["nosuch.key=1"], &["unknown field `nosuch`"]);
    bad(&bar, &["time.dt"], &["section.key=value"]);
    let s = |from: &str, to: &str| spec.replace(from, to);
    bad(&s("poisson = 0.3", "poisson = 0.7"), &[], &["material.poisson", "(-1, 0.5)"]);
    bad(&s("nx = 21", "nx = 2000"), &["geometry.ny=2000"], &["real particles", "at most"]);
    bad(&s("[output]", "[output]\nformat = \"vtk\""), &[], &["unknown field `format`"]);
    bad(&s("residual_yield = 1.0e5", "residual_yield = 6.0e5"), &[], &["material.residual_yield", "below yield_stress"]);
}
