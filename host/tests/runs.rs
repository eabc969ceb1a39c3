//! One run, one folder; interrupts that keep the work. Each test drives the `tsph` binary as a
//! user would (child processes, real signals) and checks the folder rules of docs/outputs.md:
//! a reused folder is refused (or replaced with `--force`, never mixed), files tsph did not write
//! are never deleted, the PVD lists exactly the VTU files present, a checkpoint of another run is
//! refused, a second run into a busy folder fails at once, a planted link is never written
//! through, and SIGINT/SIGTERM leave a folder that `tsph resume` completes byte for byte.

use crate::common;

use common::{bin, summary, tmp, tsph};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The shipped case file `name`, as a command-line argument.
fn case(name: &str) -> String {
    common::case(name).to_str().unwrap().to_string()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn run_args(case: &str, out: &Path, set: &[&str], extra: &[&str]) -> Vec<String> {
    let mut a = vec!["run".to_string(), case.to_string(), "--out".into(), out.to_str().unwrap().into()];
    for s in set {
        a.push("--set".into());
        a.push(s.to_string());
    }
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

fn run(case: &str, out: &Path, set: &[&str], extra: &[&str]) -> Output {
    let a = run_args(case, out, set, extra);
    tsph(&a.iter().map(String::as_str).collect::<Vec<_>>())
}

/// A 2D specimen of about 2 250 steps (some seconds): long enough to be signalled mid-run.
const LONG: [&str; 4] = ["geometry.nx=61", "geometry.ny=121", "time.dt=1.333e-5", "time.end=0.03"];

fn spawn(case: &str, out: &Path, set: &[&str], extra: &[&str]) -> Child {
    bin()
        .args(run_args(case, out, set, extra))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until the child's `history.csv.part` has at least `rows` lines (the run is stepping).
fn wait_rows(dir: &Path, rows: usize) {
    let t0 = Instant::now();
    while std::fs::read_to_string(dir.join("history.csv.part")).map(|s| s.lines().count()).unwrap_or(0) < rows {
        assert!(t0.elapsed() < Duration::from_secs(120), "the run never started stepping");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn kill(child: &Child, sig: &str) {
    let st = Command::new("kill").args([sig, &child.id().to_string()]).status().unwrap();
    assert!(st.success());
}

fn vtu_files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir.join("vtu"))
        .map(|rd| rd.map(|e| format!("vtu/{}", e.unwrap().file_name().to_string_lossy())).collect())
        .unwrap_or_default();
    v.sort();
    v
}

fn pvd_files(dir: &Path, name: &str) -> Vec<String> {
    let p = std::fs::read_to_string(dir.join(format!("{name}.pvd"))).unwrap();
    let mut v: Vec<String> = p.split("file=\"").skip(1).map(|s| s.split('"').next().unwrap().to_string()).collect();
    v.sort();
    v
}

/// The scenario of the issue: a 2D run, then a bar into the same folder. The second is refused
/// (exit 2, the folder untouched); with `--force` the folder then holds the bar's files only.
#[test]
fn a_reused_folder_is_refused_or_replaced_never_mixed() {
    let d = tmp("reuse");
    let o = run(&case("specimen_2d.toml"), &d, &["geometry.nx=21", "geometry.ny=41", "time.end=2e-3"], &["--checkpoint-every", "10"]);
    assert!(o.status.success(), "{}", err(&o));
    let before = summary(&d);
    let o = run(&case("bar_perzyna_n2.toml"), &d, &[], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("outputs of another run") && err(&o).contains("--force"), "{}", err(&o));
    assert_eq!(summary(&d), before, "a refused run must leave the folder as it was");
    let o = run(&case("bar_perzyna_n2.toml"), &d, &[], &["--force"]);
    assert!(o.status.success(), "{}", err(&o));
    let mut names: Vec<String> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    // The bar writes its history, summary, energy, final fields, one plot per probe (its case
    // file has two) and its VTU snapshots with their collection.
    assert_eq!(
        names,
        ["bar_perzyna_n2.pvd", "energy.csv", "fields.csv", "history.csv", "sigma_L.svg", "summary.json", "tsph.lock", "v_mid.svg", "vtu"],
        "only the bar's files remain"
    );
    let vtu: Vec<String> = std::fs::read_dir(d.join("vtu")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(!vtu.is_empty() && vtu.iter().all(|n| n.starts_with("bar_perzyna_n2_")), "{vtu:?}");
    // The 2D run's checkpoint went with it: nothing to resume into the bar's folder, which holds
    // the bar's complete run (and says so).
    let o = tsph(&["resume", d.to_str().unwrap()]);
    let said = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert_eq!(o.status.code(), Some(0), "{said}");
    assert!(said.contains("the run is complete"), "{said}");
    // Files tsph did not write are never deleted, even with --force.
    std::fs::write(d.join("notes.txt"), "mine").unwrap();
    let o = run(&case("bar_perzyna_n2.toml"), &d, &[], &["--force"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("notes.txt") && err(&o).contains("never deletes"), "{}", err(&o));
    assert_eq!(std::fs::read_to_string(d.join("notes.txt")).unwrap(), "mine");
}

/// Re-running with another `output.interval` (`--force`): the PVD lists exactly the VTU files
/// present, the earlier run's snapshots are gone.
#[test]
fn the_pvd_lists_exactly_the_vtu_files_present() {
    let d = tmp("pvd");
    let set = ["geometry.nx=21", "geometry.ny=41", "time.end=4e-3"];
    let o = run(&case("specimen_2d.toml"), &d, &set, &["--set", "output.interval=5e-4"]);
    assert!(o.status.success(), "{}", err(&o));
    let many = vtu_files(&d);
    assert_eq!(pvd_files(&d, "specimen_2d"), many);
    let o = run(&case("specimen_2d.toml"), &d, &set, &["--set", "output.interval=2e-3", "--force"]);
    assert!(o.status.success(), "{}", err(&o));
    let few = vtu_files(&d);
    assert!(few.len() < many.len(), "{few:?} vs {many:?}");
    assert_eq!(pvd_files(&d, "specimen_2d"), few);
}

/// A checkpoint copied from another run's folder is refused by `resume` (exit 2), with both
/// case hashes named; the run's own checkpoint is accepted and `resume` names its step.
#[test]
fn a_mismatched_checkpoint_is_refused() {
    let (a, b) = (tmp("ckpt-a"), tmp("ckpt-b"));
    for (d, case_name) in [(&a, "bar_elastic.toml"), (&b, "bar_perzyna_n2.toml")] {
        let o = bin()
            .args(run_args(&case(case_name), d, &[], &["--checkpoint-every", "50"]))
            .env("TSPH_TEST_ABORT_AFTER_STEP", "120")
            .output()
            .unwrap();
        assert!(!o.status.success());
    }
    let a_ckpt = std::fs::read(a.join("checkpoint.bin")).unwrap();
    let b_ckpt = std::fs::read(b.join("checkpoint.bin")).unwrap();
    std::fs::write(b.join("checkpoint.bin"), &a_ckpt).unwrap();
    let o = tsph(&["resume", b.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("another run's checkpoint") && err(&o).contains("case hash"), "{}", err(&o));
    std::fs::write(b.join("checkpoint.bin"), &b_ckpt).unwrap();
    let o = tsph(&["resume", b.to_str().unwrap()]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(err(&o).contains("from step 100 of"), "{}", err(&o));
    assert_eq!(summary(&b)["complete"], true);
}

/// While a run holds a folder, a second run into it fails at once (exit 2, naming the first
/// one's pid) and leaves the first one's files alone; once the first has ended, the folder is
/// free again (the lock is released on exit).
#[test]
fn a_concurrent_run_fails_at_once() {
    let d = tmp("concurrent");
    let mut first = spawn(&case("specimen_2d.toml"), &d, &LONG, &[]);
    wait_rows(&d, 3);
    let t0 = Instant::now();
    let o = run(&case("bar_elastic.toml"), &d, &[], &["--force"]);
    assert!(t0.elapsed() < Duration::from_secs(10));
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("in use by another tsph run") && err(&o).contains(&first.id().to_string()), "{}", err(&o));
    kill(&first, "-TERM");
    let st = first.wait().unwrap();
    assert_eq!(st.code(), Some(143));
    let o = run(&case("bar_elastic.toml"), &d, &[], &["--force"]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(!err(&o).contains("stale"), "a lock released on exit is not stale: {}", err(&o));
}

/// A killed run's lock file is stale: the next run takes it over with a note.
#[test]
fn a_stale_lock_is_taken_over() {
    let d = tmp("stale");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("tsph.lock"), "pid 999999999\n").unwrap();
    let o = run(&case("bar_elastic.toml"), &d, &[], &[]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(err(&o).contains("stale lock"), "{}", err(&o));
}

/// A link planted as `history.csv.part` (or any `.part` name) is removed, never written through:
/// the file it points to is unchanged.
#[test]
fn a_planted_part_link_is_not_followed() {
    let d = tmp("symlink");
    std::fs::create_dir_all(&d).unwrap();
    let victim = tmp("symlink-victim");
    std::fs::write(&victim, "precious").unwrap();
    std::os::unix::fs::symlink(&victim, d.join("history.csv.part")).unwrap();
    std::os::unix::fs::symlink(&victim, d.join("summary.json.part")).unwrap();
    let o = run(&case("bar_elastic.toml"), &d, &[], &["--force"]);
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    // The writer itself, with a link planted between the folder check and the write.
    let p = d.join("x.svg");
    std::os::unix::fs::symlink(&victim, d.join("x.svg.part")).unwrap();
    tsph_host::outputs::write::write_atomic(&p, b"new").unwrap();
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
}

/// Signals `sig` mid-run, checks the interrupted folder (exit code, summary, checkpoint, every
/// output), then resumes it and compares every output with an uninterrupted run byte for byte.
fn interrupt_and_resume(sig: &str, code: i32, name: &str, quiet: bool) {
    let full = tmp(&format!("{name}-full"));
    let o = run(&case("specimen_2d.toml"), &full, &LONG, if quiet { &["--quiet"] } else { &[] });
    assert!(o.status.success(), "{}", err(&o));
    // Progress (stderr is not a terminal here): a line per 10 % once the run has lasted a second
    // (this one lasts some seconds), none with --quiet; nothing of it in the data files.
    let lines = err(&o).lines().filter(|l| l.starts_with("progress:")).count();
    if quiet {
        assert_eq!(lines, 0, "{}", err(&o));
    } else {
        assert!((1..=9).contains(&lines), "{}", err(&o));
    }
    let total = summary(&full)["steps"].as_u64().unwrap();
    let cut = tmp(&format!("{name}-cut"));
    // No --checkpoint-every: the checkpoint is written at the interrupt.
    let child = spawn(&case("specimen_2d.toml"), &cut, &LONG, &[]);
    wait_rows(&cut, 200);
    kill(&child, sig);
    let t0 = Instant::now();
    let o = child.wait_with_output().unwrap();
    assert!(t0.elapsed() < Duration::from_secs(30), "the run must stop after the current step");
    assert_eq!(o.status.code(), Some(code), "{}", err(&o));
    assert!(err(&o).contains("interrupted by") && err(&o).contains("tsph resume"), "{}", err(&o));
    let s = summary(&cut);
    assert_eq!(s["complete"], false);
    let steps = s["steps"].as_u64().unwrap();
    assert!(s["failure"].as_str().unwrap().contains(&format!("at step {steps} of {total}")), "{s}");
    assert!(steps < total, "{steps}");
    for f in ["history.csv", "fields.csv", "checkpoint.bin", "evp.svg", "deformed.svg", "specimen_2d.pvd"] {
        assert!(cut.join(f).exists(), "{f} missing after the interrupt");
    }
    let rows = std::fs::read_to_string(cut.join("history.csv")).unwrap().lines().count() as u64;
    assert_eq!(rows, steps + 2, "header, t = 0 and one row per step taken");
    assert_eq!(pvd_files(&cut, "specimen_2d"), vtu_files(&cut));
    let wall_before = s["wall_seconds"].as_f64().unwrap();
    let o = tsph(&["resume", cut.to_str().unwrap()]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(err(&o).contains(&format!("from step {steps} of {total}")), "{}", err(&o));
    let mut files = vec!["history.csv".to_string(), "fields.csv".into(), "energy.csv".into(), "specimen_2d.pvd".into()];
    files.extend(vtu_files(&full));
    assert_eq!(vtu_files(&full), vtu_files(&cut));
    for f in &files {
        assert!(std::fs::read(full.join(f)).unwrap() == std::fs::read(cut.join(f)).unwrap(), "{f} differs after {sig} and resume");
    }
    let (a, b) = (summary(&full), summary(&cut));
    assert_eq!(a["checksum"], b["checksum"]);
    assert_eq!(b["complete"], true);
    assert!(b["wall_seconds"].as_f64().unwrap() > wall_before, "the wall time covers both pieces");
}

#[test]
fn sigint_keeps_the_work_and_resume_completes_it() {
    interrupt_and_resume("-INT", 130, "int", false);
}

/// SIGHUP (the terminal went away) is treated as SIGTERM, with its own exit code, 129.
#[test]
fn sighup_keeps_the_work_and_resume_completes_it() {
    interrupt_and_resume("-HUP", 129, "hup", true);
}

#[test]
fn sigterm_keeps_the_work_and_resume_completes_it() {
    interrupt_and_resume("-TERM", 143, "term", true);
}

/// The other signals whose default action would end the process (a batch system's CPU limit, a
/// stray `kill -USR1`) get the same treatment, with 128 + the signal's number as exit code
/// (POSIX numbers on Linux: QUIT 3, USR1 10, XCPU 24).
#[test]
fn other_terminating_signals_keep_the_work_too() {
    for (sig, code, name) in [("-USR1", 138, "usr1"), ("-QUIT", 131, "quit"), ("-XCPU", 152, "xcpu")] {
        interrupt_and_resume(sig, code, name, true);
    }
}

/// A second Ctrl-C does not wait for the step: the process ends at once with 130, and the
/// folder is left as after a kill (only complete files, `.part` files, and a summary that says
/// the run is not complete).
#[test]
fn a_second_sigint_aborts_at_once() {
    let d = tmp("twice");
    let mut child = spawn(&case("specimen_2d.toml"), &d, &LONG, &[]);
    wait_rows(&d, 50);
    kill(&child, "-INT");
    kill(&child, "-INT");
    let st = child.wait().unwrap();
    assert_eq!(st.code(), Some(130));
    assert_eq!(summary(&d)["complete"], false);
}

/// A closed stdout (`tsph run ... | head -c 0`) is not an error: no panic, the exit code of the
/// run itself (0), every output written.
#[test]
fn a_closed_pipe_ends_quietly() {
    let d = tmp("pipe");
    let mut child = spawn(&case("bar_elastic.toml"), &d, &[], &[]);
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(!err(&o).contains("panicked") && err(&o).is_empty(), "{}", err(&o));
    assert_eq!(summary(&d)["complete"], true);
}

/// `bench` and `paper` carry the paper's cases inside the binary: they work from a directory
/// with no `host/cases` in it.
#[test]
fn bench_and_paper_run_from_another_directory() {
    use std::io::Read as _;
    let cwd = tmp("elsewhere");
    std::fs::create_dir_all(&cwd).unwrap();
    let o = bin()
        .args(["bench", "--quick", "--json", "--only", "bar_1d", "--method", "tsph"])
        .current_dir(&cwd)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", err(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["workloads"][0]["name"], "bar_1d");
    // paper: its first run completes (then the rest is not waited for).
    let mut child = bin()
        .args(["paper", "--out", "p"])
        .current_dir(&cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let first = cwd.join("p/runs/bar_elastic_tsph/summary.json");
    let t0 = Instant::now();
    while !std::fs::read_to_string(&first).is_ok_and(|s| s.contains("\"complete\": true")) {
        if let Some(st) = child.try_wait().unwrap() {
            let mut e = String::new();
            child.stderr.take().unwrap().read_to_string(&mut e).unwrap();
            panic!("paper ended early ({st}): {e}");
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "paper never completed its first run");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
}

/// A failing command leaves no empty output folder behind.
#[test]
fn a_failing_command_leaves_no_empty_folder() {
    let out = tmp("nofolder");
    let o = tsph(&["paper", "--out", out.to_str().unwrap(), "--cases", "/nonexistent/cases"]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(!out.exists(), "paper left {}", out.display());
    let o = run(&case("bar_elastic.toml"), &out, &["time.dt=1"], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(!out.exists(), "run left {}", out.display());
}

/// On a numerical failure the last good state is written as a snapshot, listed in the PVD, and
/// the message gives the failing particle's position. Expected snapshot: the one an identical
/// run writes at that step in the ordinary way (snapshots every 25 steps include step 175), byte
/// for byte (runs are deterministic).
#[test]
fn a_failure_writes_the_last_good_state() {
    let (a, b) = (tmp("fail-25"), tmp("fail-30"));
    let o = run(&case("specimen_2d.toml"), &a, &["material.residual_yield=0", "output.interval=1e-3"], &[]);
    assert_eq!(o.status.code(), Some(1));
    let o = run(&case("specimen_2d.toml"), &b, &["material.residual_yield=0", "output.interval=1.2e-3"], &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("the last good step is 175"), "{}", err(&o));
    // Particle 20 of the 21 x 41 lattice is corner A, (0.5, 0).
    assert!(err(&o).contains("at (x, y) = (5.000000e-1, 0.000000e0) m"), "{}", err(&o));
    let f = "vtu/specimen_2d_000175.vtu";
    assert!(std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(), "the last good state differs");
    assert_eq!(pvd_files(&b, "specimen_2d"), vtu_files(&b));
    assert!(pvd_files(&b, "specimen_2d").contains(&f.to_string()));
    let s = summary(&b);
    assert_eq!(s["complete"], false);
    assert!(s["missing"].as_array().unwrap().iter().any(|m| m == "fields.csv"), "{s}");
}

/// `tsph check`: the dry run prints the Courant number and the stability limit (for the elastic
/// bar: c = sqrt(E / rho) = 200 m/s, dx = 1/99 m, dt = 5e-5 s, so c dt / dx = 0.99 and the limit
/// dx / c = 5.050505e-5 s), the particle counts and steps, and writes nothing; a bad case exits 2.
#[test]
fn check_is_a_dry_run() {
    let cwd = tmp("check");
    std::fs::create_dir_all(&cwd).unwrap();
    let o = bin().args(["check", &case("bar_elastic.toml")]).current_dir(&cwd).output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
    let t = String::from_utf8_lossy(&o.stdout);
    for w in ["c dt / dx = 0.9900", "5.050505e-5 s: stable", "100 real + 99 virtual", "240 steps", "run time", "output", "memory"] {
        assert!(t.contains(w), "{w:?} not in {t}");
    }
    assert_eq!(std::fs::read_dir(&cwd).unwrap().count(), 0, "check wrote something");
    let o = tsph(&["check", &case("specimen_2d.toml"), "--set", "geometry.nx=41", "--set", "geometry.ny=81"]);
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(t.contains("3321 real + 3200 virtual") && t.contains("c dt / dy"), "{t}");
    let o = tsph(&["check", &case("bar_elastic.toml"), "--set", "time.dt=1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("stability limit"), "{}", err(&o));
}

/// A disk that fills up while the maps are written (injected: the write of `evp.svg` fails):
/// exit 1, and summary.json, written after, says the run is not complete and names what is
/// missing; no summary of an earlier run survives (the folder was emptied first).
#[test]
fn a_failed_write_leaves_a_consistent_folder() {
    let d = tmp("diskfull");
    let o = run(&case("specimen_2d.toml"), &d, &[], &[]);
    assert!(o.status.success());
    let o = bin()
        .args(run_args(&case("specimen_2d.toml"), &d, &[], &["--force"]))
        .env("TSPH_TEST_FAIL_WRITE", "evp.svg")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert!(err(&o).contains("evp.svg") && err(&o).contains("no space"), "{}", err(&o));
    let s = summary(&d);
    assert_eq!(s["complete"], false);
    let missing: Vec<&str> = s["missing"].as_array().unwrap().iter().map(|m| m.as_str().unwrap()).collect();
    assert!(missing.contains(&"evp.svg") && missing.contains(&"deformed.svg") && !missing.contains(&"fields.csv"), "{missing:?}");
    assert!(!d.join("evp.svg").exists());
}
