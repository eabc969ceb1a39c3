//! Hostile input, round 3 (issue 27): hard-linked locks, special files, failed runs that did not
//! say why, foreign and forged checkpoints, `--set` that dropped TOML or could not reach arrays of
//! tables, absurd time functions, `tsph paper` through a link, refused resumes that had changed
//! the folder, `--force` deleting a user's files. Each test names the item of the issue it
//! covers; each expectation is the "What to build" unless the test says otherwise.

use crate::common;

use common::{bin, case, fresh, run_command, summary};
use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};
use tsph_host::case::{self as tcase, setup, InputError};
use tsph_host::run::checkpoint::Checkpoint;

/// Waits for `child` at most `secs` seconds; kills it and fails the test if it is still running
/// (a command that blocks is the failure these tests look for).
fn within(mut child: Child, secs: u64, what: &str) -> Output {
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(secs) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running after {secs} s (blocked)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn spawn(args: &[&str]) -> Child {
    bin().args(args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file below `dir` with its bytes, sorted: a folder's whole state.
fn state(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n != "tsph.lock") {
                out.push((p.strip_prefix(dir).unwrap().to_path_buf(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// Copies the files of `from` (and its `vtu/`) into `to`.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to.join("vtu")).unwrap();
    for (rel, bytes) in state(from) {
        std::fs::write(to.join(rel), bytes).unwrap();
    }
}

/// Validates `text` (as file `case.toml`) with `set`.
fn prepare(text: &str, set: &[&str]) -> Result<setup::Setup, InputError> {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let l = tcase::parse("case.toml".into(), text.into(), &set)?;
    setup::prepare(&l)
}

/// The message of the refusal of `text` with `set`; checks it names every `expect`.
fn refused(text: &str, set: &[&str], expect: &[&str]) -> String {
    let e = match prepare(text, set) {
        Ok(_) => panic!("accepted: {set:?}"),
        Err(e) => e.to_string(),
    };
    for x in expect {
        assert!(e.contains(x), "message lacks {x:?}: {e}");
    }
    e
}

fn text(name: &str) -> String {
    std::fs::read_to_string(case(name)).unwrap()
}

/// A run of the elastic bar killed (as `kill -9`) after step 120 with a checkpoint every 50
/// steps: the folder holds `checkpoint.bin` at step 100, the placeholder summary, and the
/// snapshots up to step 120.
fn killed_bar(tag: &str, set: &[&str]) -> PathBuf {
    let d = fresh(tag);
    let mut c = run_command(&case("bar_elastic.toml"), &d, set);
    c.args(["--checkpoint-every", "50"]).env("TSPH_TEST_ABORT_AFTER_STEP", "120");
    let o = c.output().unwrap();
    assert!(!o.status.success());
    assert!(d.join("checkpoint.bin").exists(), "{}", stderr(&o));
    d
}

fn resume(dir: &Path) -> Output {
    within(spawn(&["resume", s(dir), "--quiet"]), 60, "resume")
}

/// Item 1: a hard link as `tsph.lock` (the reproduction of the issue: `ln victim f/tsph.lock`) is
/// refused with exit 2, naming it, and the file it links to keeps its bytes; so is a FIFO. Before,
/// the run exited 0 and emptied the victim.
#[test]
fn item_1_a_hard_linked_lock_is_refused_and_nothing_outside_is_truncated() {
    let root = fresh("hardlink");
    std::fs::create_dir_all(root.join("f")).unwrap();
    let victim = root.join("victim");
    std::fs::write(&victim, "data\n").unwrap();
    std::fs::hard_link(&victim, root.join("f/tsph.lock")).unwrap();
    let o = run_command(&case("bar_elastic.toml"), &root.join("f"), &[]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("tsph.lock") && stderr(&o).contains("hard link"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "data\n");
    // `tsph resume` of a killed run whose lock is replaced by a hard link takes it the same way.
    let k = killed_bar("hardlink-resume", &[]);
    std::fs::remove_file(k.join("tsph.lock")).unwrap();
    std::fs::hard_link(&victim, k.join("tsph.lock")).unwrap();
    let o = resume(&k);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("hard link"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "data\n");
    let _ = std::fs::remove_dir_all(&root);
    let _ = std::fs::remove_dir_all(&k);
}

/// Item 2: a case file that is a FIFO nobody writes, or `/dev/zero`, and a `checkpoint.bin` that
/// is a FIFO, are refused at once (exit 2, "FIFO" / "device"); before, the first blocked in
/// `open()` and the second read until killed for memory. A case file beyond the documented 16 MiB
/// is refused by its size (a sparse file: nothing is read).
#[test]
fn item_2_special_files_are_refused_without_blocking() {
    let root = fresh("fifo");
    std::fs::create_dir_all(&root).unwrap();
    let fifo = root.join("case.toml");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    for (file, expect) in [(s(&fifo), "FIFO"), ("/dev/zero", "device")] {
        let o = within(spawn(&["check", file]), 10, file);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{}", stderr(&o));
        let out = root.join("out");
        let o = within(spawn(&["run", file, "--out", s(&out), "--quiet"]), 10, file);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    }
    let big = root.join("big.toml");
    std::fs::File::create(&big).unwrap().set_len(17 << 20).unwrap();
    let o = within(spawn(&["check", s(&big)]), 10, "big");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("bytes"), "{}", stderr(&o));

    let d = killed_bar("fifo-ckpt", &[]);
    std::fs::remove_file(d.join("checkpoint.bin")).unwrap();
    assert!(std::process::Command::new("mkfifo").arg(d.join("checkpoint.bin")).status().unwrap().success());
    let o = within(spawn(&["resume", s(&d), "--quiet"]), 10, "fifo checkpoint");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("FIFO"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&root);
    let _ = std::fs::remove_dir_all(&d);
}

/// Item 3: a failed run's `summary.json` carries the error as printed, not the placeholder's
/// "has not finished". (a) The final summary cannot be created (a full disk after the
/// placeholder was written, simulated by the test hook `TSPH_TEST_FAIL_WRITE=summary.json@2`): it
/// replaces the placeholder in place. (b) A probe plot
/// cannot be written: the outputs after it (the other plot, `fields.csv`, `energy.csv`, the
/// `.pvd`) are still written and the summary names the failure. (c) Memory refused (`ulimit -v`,
/// as item 11 of issue 16): the summary says "out of memory".
#[test]
fn item_3_a_failed_run_says_why_and_keeps_what_was_computed() {
    let d = fresh("full-summary");
    let o = run_command(&case("bar_elastic.toml"), &d, &[]).env("TSPH_TEST_FAIL_WRITE", "summary.json@2").output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v = summary(&d);
    assert_eq!(v["complete"], false);
    let f = v["failure"].as_str().unwrap();
    assert!(f.contains("summary.json") && f.contains("injected") && !f.contains("has not finished"), "{f}");

    let d2 = fresh("full-svg");
    let o = run_command(&case("bar_elastic.toml"), &d2, &[]).env("TSPH_TEST_FAIL_WRITE", "sigma_L.svg").output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v = summary(&d2);
    assert!(v["failure"].as_str().unwrap().contains("sigma_L.svg"), "{v}");
    assert!(v["missing"].as_array().unwrap().iter().any(|m| m == "sigma_L.svg"), "{v}");
    for kept in ["history.csv", "v_mid.svg", "fields.csv", "energy.csv", "bar_elastic.pvd"] {
        assert!(d2.join(kept).exists(), "{kept} not kept");
    }

    let d3 = fresh("oom");
    let spec = case("specimen_2d.toml");
    let script = "ulimit -v 600000 && exec \"$0\" \"$@\"";
    let o = std::process::Command::new("sh")
        .args(["-c", script, env!("CARGO_BIN_EXE_tsph"), "run", s(&spec), "--out", s(&d3), "--quiet"])
        .args(["--set", "geometry.nx=201", "--set", "geometry.ny=401", "--set", "time.dt=4e-6", "--set", "time.end=8e-6"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let f = summary(&d3)["failure"].as_str().unwrap().to_string();
    assert!(f.contains("out of memory"), "{f}");
    for d in [d, d2, d3] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Item 4: a checkpoint and summary of one run copied together into another run's folder are
/// refused (exit 2), the folder unchanged: when the runs' case names differ the folder holds
/// files a run of the checkpoint's case does not write; when they are the same, `history.csv`
/// differs from the checkpoint's rows (the other run pushed at 2 m/s: `v_mid` differs from the
/// step the wave reaches it, 2.5 ms = step 50, before the checkpoint's step 100). Before, the
/// resume exited 0 and left both runs' files in one folder.
#[test]
fn item_4_a_foreign_checkpoint_and_summary_pair_is_refused() {
    let a = killed_bar("foreign-a", &[]);
    for (tag, set) in [("foreign-b-name", vec!["case.name=other"]), ("foreign-b-same", vec!["loading.velocity=2.0"])] {
        let b = fresh(tag);
        common::run(&case("bar_elastic.toml"), &b, &set);
        for f in ["checkpoint.bin", "summary.json"] {
            std::fs::copy(a.join(f), b.join(f)).unwrap();
        }
        let before = state(&b);
        let o = resume(&b);
        assert_eq!(o.status.code(), Some(2), "{tag}: {}", stderr(&o));
        assert!(stderr(&o).contains("another run") || stderr(&o).contains("does not write"), "{tag}: {}", stderr(&o));
        assert!(state(&b) == before, "{tag}: the refused resume changed the folder");
        let _ = std::fs::remove_dir_all(&b);
    }
    // The pair in its own folder resumes (the check refuses only what does not belong).
    let o = resume(&a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&a);
}

/// Item 5: a `--set` value is one TOML value: a second line, a table header or a second key is
/// refused at the `--set` (before, exit 0 with the extra keys ignored). Issue 26: `--set` reaches
/// entries of arrays of tables (`boundary[0].normal`, `probe[1].x`; before, "arrays of tables
/// cannot be set"), and an index past the file's tables is refused.
#[test]
fn item_5_set_takes_one_value_and_reaches_arrays_of_tables() {
    let bar = text("bar_elastic.toml");
    for set in ["time.dt=2e-4\n[case]\nbogus=1", "time.dt=2e-4\ntime.end=2e-3", "time.dt=2e-4\rtime.end=2e-3"] {
        refused(&bar, &[set], &["--set", "one TOML value"]);
    }
    assert!(prepare(&bar, &["time.dt=2.5e-5"]).is_ok());
    let plane = text("plane_wave_2d.toml");
    let s = prepare(&plane, &["boundary[3].normal=-2.5", "probe[1].x=0.05"]).unwrap();
    let faces = s.boundary.as_ref().unwrap();
    assert!(format!("{:?}", faces[3].normal).contains("value: -2.5"), "{:?}", faces[3].normal);
    assert_eq!(s.probes[1].x[0], 0.05);
    // Into an inline table, and the whole table.
    let s = prepare(&plane, &["boundary[3].time.duration=1e-3"]).unwrap();
    assert!(format!("{:?}", s.boundary.unwrap()[3].normal).contains("0.001"));
    assert!(prepare(&plane, &["boundary[3].time={ shape = \"ramp\", rise = 1e-3 }"]).is_ok());
    refused(&plane, &["boundary[9].normal=1"], &["boundary[9]", "4 [[boundary]] tables"]);
    refused(&plane, &["boundary[x].normal=1"], &["section[i].key"]);
    refused(&plane, &["time[0].dt=1"], &["not an array of tables"]);
    // An error in an entry set from the command line names that --set.
    refused(&plane, &["boundary[3].normal=nan"], &["--set boundary[3].normal", "boundary.normal"]);
}

/// Item 6: absurd time-function parameters are refused at validation, naming `boundary.time`
/// with file and line (before: accepted, then "numerical failure" at step 1): a Ricker or sine
/// frequency of more than one period per step (1e308 Hz), a Ricker delay after the run's end
/// (1e308 s), a table whose values make the load overflow (1e308). Item 10's second half:
/// `material.density = 1e308` or `young = 1e308` is blamed on that key, not `loading.velocity`.
#[test]
fn item_6_time_functions_are_validated_by_meaning_at_their_line() {
    let plane = text("plane_wave_2d.toml");
    let line = plane.lines().position(|l| l.starts_with("time = { shape = \"pulse\"")).unwrap() + 1;
    let at = format!("case.toml:{line}");
    for (tf, expect) in [
        ("{ shape = \"ricker\", frequency = 1e308, delay = 1e-3 }", "period per time step"),
        ("{ shape = \"sine\", frequency = 1e308 }", "period per time step"),
        ("{ shape = \"sine\", frequency = 3e4 }", "period per time step"),
        ("{ shape = \"ricker\", frequency = 1e3, delay = 1e308 }", "after the run's end"),
        ("{ shape = \"table\", t = [0.0, 1e-3], value = [0.0, 1e308] }", "too large for f64"),
    ] {
        let t = plane.replace("time = { shape = \"pulse\", duration = 2.0e-3 }", &format!("time = {tf}"));
        let e = refused(&t, &[], &["`boundary.time`", &at, expect]);
        assert!(!e.contains("time.value"), "{e}");
    }
    // The same values well inside the limits are accepted (2e4 Hz < 1 / dt = 2.5e4 Hz).
    for tf in ["{ shape = \"ricker\", frequency = 2e4, delay = 1e-3 }", "{ shape = \"table\", t = [0.0, 1e-3], value = [0.0, 1e6] }"] {
        let t = plane.replace("time = { shape = \"pulse\", duration = 2.0e-3 }", &format!("time = {tf}"));
        assert!(prepare(&t, &[]).is_ok(), "{tf}");
    }
    let bar = text("bar_elastic.toml");
    for key in ["density", "young"] {
        let e = refused(&bar, &[&format!("material.{key}=1e308")], &[&format!("material.{key}")]);
        assert!(!e.contains("loading.velocity"), "{e}");
    }
}

/// Item 7: a forged checkpoint (checksums made to match, as `Checkpoint::encode` does) is
/// refused: a largest speed of 1e300 m/s (the bound is 10 m/s: 10 times the 1 m/s load,
/// docs/robustness.md), a snapshot name that is not in the folder, a wall-clock time of 1.7e308
/// s, rows at times other than `i dt`. Before, each resumed and exited 0.
#[test]
fn item_7_a_forged_checkpoint_is_refused() {
    let a = killed_bar("forged", &[]);
    let good = Checkpoint::load(&a).unwrap();
    let forgeries: Vec<(&str, Checkpoint, &str)> = vec![
        ("max_speed", Checkpoint { max_speed: 1e300, ..good.clone() }, "largest speed"),
        ("snapshot", { let mut k = good.clone(); k.vtu.push((1e-3, "vtu/bar_elastic_000099.vtu".into())); k }, "lacks"),
        ("wall", Checkpoint { wall: 1.7e308, ..good.clone() }, "wall-clock"),
        ("time", { let mut k = good.clone(); k.rows[3].0 = 1.0; k.checksum = tsph_host::run::checkpoint::rows_checksum(&k.rows); k }, "forged"),
    ];
    for (what, k, expect) in forgeries {
        let d = fresh(&format!("forged-{what}"));
        copy_dir(&a, &d);
        std::fs::write(d.join("checkpoint.bin"), k.encode()).unwrap();
        let o = resume(&d);
        assert_eq!(o.status.code(), Some(2), "{what}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{what}: {}", stderr(&o));
        let _ = std::fs::remove_dir_all(&d);
    }
    let _ = std::fs::remove_dir_all(&a);
}

/// Item 8: `tsph paper --out P` with `P/runs` a link to another folder is refused at once
/// (exit 2), nothing written into the link's target (before, the 19 run folders went there).
#[test]
fn item_8_paper_does_not_follow_a_planted_link() {
    let root = fresh("paper-link");
    let (p, x) = (root.join("P"), root.join("X"));
    std::fs::create_dir_all(&p).unwrap();
    std::fs::create_dir_all(&x).unwrap();
    std::os::unix::fs::symlink(&x, p.join("runs")).unwrap();
    let o = within(spawn(&["paper", "--out", s(&p)]), 20, "paper");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("symbolic link"), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(&x).unwrap().count(), 0);
    let _ = std::fs::remove_dir_all(&root);
}

/// Item 9: a resume refused because its checkpoint does not fit the case (its state cut short)
/// leaves the folder as it was: a complete run's summary and snapshots are kept (before, the
/// summary became the placeholder and the snapshots after the checkpoint were deleted).
#[test]
fn item_9_a_refused_resume_changes_nothing() {
    let a = killed_bar("refused-a", &[]);
    let d = fresh("refused-complete");
    common::run(&case("bar_elastic.toml"), &d, &[]);
    let mut k = Checkpoint::load(&a).unwrap();
    k.state[0].truncate(10);
    std::fs::write(d.join("checkpoint.bin"), k.encode()).unwrap();
    let before = state(&d);
    let o = resume(&d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("does not fit"), "{}", stderr(&o));
    assert!(state(&d) == before, "the refused resume changed the folder");
    assert_eq!(summary(&d)["complete"], true);
    for p in [a, d] {
        let _ = std::fs::remove_dir_all(p);
    }
}

/// Item 10: `--force` removes only the files the folder's run recorded as its own: a user's
/// `notes.csv` and `plot.svg` in a run's folder make it refused (exit 2) and are kept (before,
/// deleted by their extension). The run's own files alone are replaced.
#[test]
fn item_10_force_deletes_only_recorded_files() {
    let d = fresh("force");
    common::run(&case("bar_elastic.toml"), &d, &[]);
    assert!(summary(&d)["files"].as_array().unwrap().iter().any(|f| f == "history.csv"));
    std::fs::write(d.join("notes.csv"), "mine").unwrap();
    std::fs::write(d.join("plot.svg"), "mine").unwrap();
    let o = run_command(&case("bar_elastic.toml"), &d, &[]).arg("--force").output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("notes.csv"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(d.join("notes.csv")).unwrap(), "mine");
    assert_eq!(std::fs::read_to_string(d.join("plot.svg")).unwrap(), "mine");
    std::fs::remove_file(d.join("notes.csv")).unwrap();
    std::fs::remove_file(d.join("plot.svg")).unwrap();
    let o = run_command(&case("bar_elastic.toml"), &d, &["case.name=renamed"]).arg("--force").output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!d.join("bar_elastic.pvd").exists() && d.join("renamed.pvd").exists());
    let _ = std::fs::remove_dir_all(&d);
}
