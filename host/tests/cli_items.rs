//! Small command-line behaviours of issue 26: `time.courant`, `tsph resume` of a complete run, a
//! probe outside the body along y.

use crate::common;
use common::{case, fresh, run_command, tsph};

/// `time.courant = 0.9` instead of `time.dt`: the step is 0.9 times the stability limit that
/// `tsph check` reports on the same case (`dt <= 1.0000 min(dx)/c = L s`), and `check` prints the
/// step chosen. Expected value: the check's own limit times 0.9 (the definition of the key).
#[test]
fn courant_takes_the_step_from_the_stability_limit() {
    let dir = fresh("courant");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(case("specimen_2d.toml")).unwrap();
    let line = text.lines().find(|l| l.trim_start().starts_with("dt ")).unwrap();
    let file = dir.join("c.toml");
    std::fs::write(&file, text.replace(line, "courant = 0.9")).unwrap();
    let o = tsph(&["check", file.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", String::from_utf8_lossy(&o.stderr));
    let num = |after: &str, before: &str| -> f64 {
        let l = out.lines().find(|l| l.contains(after)).unwrap_or_else(|| panic!("{after}: {out}"));
        l.split(after).nth(1).unwrap().split(before).next().unwrap().trim().parse().unwrap()
    };
    let limit = num("min(dx)/c = ", " s");
    let dt = num("steps of dt = ", " s");
    assert!((dt / (0.9 * limit) - 1.0).abs() < 1e-6, "dt {dt} vs 0.9 x {limit}");
    assert!(out.contains("chosen by time.courant = 0.9"), "{out}");
    // Both keys, neither, or a Courant number outside (0, 1]: refused, naming the key.
    let err = |set: &[&str], f: &std::path::Path| {
        let mut c = common::bin();
        c.arg("check").arg(f);
        for s in set {
            c.arg("--set").arg(s);
        }
        let o = c.output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{set:?}");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(err(&["time.dt=1e-5"], &file).contains("`time.courant` cannot be given with `time.dt`"));
    assert!(err(&["time.courant=1.5"], &file).contains("`time.courant` must be in (0, 1]"));
    std::fs::write(&file, text.replace(line, "")).unwrap();
    assert!(err(&[], &file).contains("`time.dt` is required, or `time.courant`"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `tsph resume` of a folder whose run is complete (the run removed its checkpoint) says so and
/// exits 0, instead of failing to read the checkpoint.
#[test]
fn resume_of_a_complete_run_says_it_is_complete() {
    let out = fresh("complete");
    let o = run_command(&case("bar_elastic.toml"), &out, &["time.end=1e-3"]).output().unwrap();
    assert!(o.status.success());
    let r = tsph(&["resume", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success() && text.contains("the run is complete"), "{text}{}", String::from_utf8_lossy(&r.stderr));
    let _ = std::fs::remove_dir_all(&out);
}

/// A probe whose y lies outside the specimen names `probe.y`, not `probe.x`.
#[test]
fn probe_outside_in_y_names_y() {
    let dir = fresh("probe");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("p.toml");
    let text = std::fs::read_to_string(case("specimen_2d.toml")).unwrap() + "\n[[probe]]\nname = \"p\"\nfield = \"syy\"\nx = 0.1\ny = 5.0\n";
    std::fs::write(&file, text).unwrap();
    let o = tsph(&["check", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("`probe.y` position (0.1, 5) of probe `p` is outside the body"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
