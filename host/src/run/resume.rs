//! `tsph resume`: everything a resume depends on, checked before the folder is changed.
//!
//! A checkpoint is refused (exit code 2, the folder untouched) unless it belongs to the run whose
//! files are in the folder and could have been written by a run of its case:
//! - the folder's `summary.json` names the checkpoint's case hash;
//! - every file in the folder is one a run of the case writes (no other run's outputs, no file
//!   tsph does not write), and `history.csv`, if there, agrees with the checkpoint's rows as far
//!   as both go;
//! - the step is within the case's steps, each history row has one value per probe at time
//!   `i dt`, the largest speed is within the blow-up bound of [`crate::run::guard`], the first
//!   yield within the steps run, the wall-clock time below [`WALL_MAX`];
//! - every snapshot it lists is `vtu/<case>_NNNNNN.vtu` of a step taken, and is in the folder;
//! - its state fits the case and its speeds are within the blow-up bound too.

use crate::case::file::InputError;
use crate::case::setup::Setup;
use crate::error::RunError;
use crate::run::checkpoint::{case_hash, Checkpoint, FILE};
use crate::run::session::Run;
use std::io::BufRead;
use std::path::Path;

/// Largest wall-clock time a checkpoint may hold [s]: 1e9 s, 32 years of computing.
pub const WALL_MAX: f64 = 1e9;

fn refuse(out: &Path, file: &str, m: String) -> RunError {
    RunError::Input(InputError {
        location: out.join(file).display().to_string(),
        message: format!("{m}; refusing to resume (the folder is left as it is)"),
    })
}

/// Refuses a checkpoint of another run than the one the folder's `summary.json` names.
fn same_run(out: &Path, k: &Checkpoint) -> Result<(), RunError> {
    let bad = |m: String| refuse(out, "summary.json", m);
    let text = crate::case::file::read_regular(&out.join("summary.json"), 64 << 20)
        .map_err(|e| e.to_string())
        .and_then(|b| String::from_utf8(b).map_err(|_| "not UTF-8".to_string()))
        .map_err(|e| bad(format!("cannot read it ({e}): cannot tell which run the folder holds")))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(format!("not valid JSON ({e})")))?;
    let mine = format!("{:016x}", case_hash(&k.case_text, &k.overrides));
    match v.get("case_hash").and_then(|h| h.as_str()) {
        Some(h) if h == mine => Ok(()),
        Some(h) => Err(bad(format!(
            "the folder holds a run of case hash {h} (`{}`), checkpoint.bin one of case hash {mine} (`{}`): it is another run's checkpoint",
            v.get("case").and_then(|c| c.as_str()).unwrap_or("?"),
            k.case_file
        ))),
        None => Err(bad("it names no case_hash: cannot tell which run the folder holds".into())),
    }
}

/// The step of the snapshot name `n` of a run of `s` (`vtu/<case>_NNNNNN.vtu`), if it is one.
fn snapshot_step(s: &Setup, n: &str) -> Option<u64> {
    let digits = n.strip_prefix("vtu/")?.strip_prefix(s.name.as_str())?.strip_prefix('_')?.strip_suffix(".vtu")?;
    (digits.len() >= 6 && digits.chars().all(|c| c.is_ascii_digit())).then(|| digits.parse().ok())?
}

/// Checks the checkpoint `k` against the folder `out` and the case `s` (see the module's text);
/// changes nothing.
pub fn check(s: &Setup, out: &Path, k: &Checkpoint) -> Result<(), RunError> {
    same_run(out, k)?;
    let bad = |m: String| refuse(out, FILE, m);
    if k.step > s.steps {
        return Err(bad(format!("checkpoint at step {} is past the case's {} steps", k.step, s.steps)));
    }
    for (i, (t, row)) in k.rows.iter().enumerate() {
        if row.len() != s.probes.len() {
            return Err(bad(format!("checkpoint rows hold {} values, the case has {} probes", row.len(), s.probes.len())));
        }
        if t.to_bits() != (i as f64 * s.dt).to_bits() {
            return Err(bad(format!("checkpoint row {i} is at t = {t:e} s, not at {i} dt = {:e} s (forged)", i as f64 * s.dt)));
        }
    }
    if k.max_speed < 0.0 {
        return Err(bad(format!("checkpoint's largest speed {:e} m/s is negative (forged)", k.max_speed)));
    }
    crate::run::guard::check_speed(s, k.max_speed, k.step).map_err(|why| bad(format!("checkpoint's largest speed: {why}")))?;
    if k.wall > WALL_MAX {
        return Err(bad(format!("checkpoint's wall-clock time {:e} s is more than {WALL_MAX:e} s (forged)", k.wall)));
    }
    if let Some(t) = k.first_yield {
        if !(0.0..=k.step as f64 * s.dt).contains(&t) {
            return Err(bad(format!("checkpoint's first yield time {t:e} s is not within the {} steps run (forged)", k.step)));
        }
    }
    let foreign = crate::run::folder::foreign_to(out, s).map_err(|e| RunError::Io(format!("cannot list {}: {e}", out.display())))?;
    if !foreign.is_empty() {
        return Err(refuse(
            out,
            "",
            format!(
                "the folder holds files a run of `{}` does not write ({}): another run's, or not tsph's",
                s.name,
                crate::run::folder::list(&foreign)
            ),
        ));
    }
    for (_, n) in &k.vtu {
        if snapshot_step(s, n).is_none_or(|m| m > k.step) {
            return Err(bad(format!("checkpoint names a snapshot {} that a run of `{}` up to step {} does not write (forged)", crate::case::file::clip(n), s.name, k.step)));
        }
        let p = out.join(n);
        match std::fs::symlink_metadata(&p) {
            Ok(m) => crate::run::folder::own_file(out, n, &m)?,
            Err(e) => return Err(bad(format!("checkpoint names the snapshot {n}, which the folder lacks ({e})"))),
        }
    }
    history_agrees(s, out, k)
}

/// Refuses a `history.csv` whose header or first rows differ from the checkpoint's.
fn history_agrees(s: &Setup, out: &Path, k: &Checkpoint) -> Result<(), RunError> {
    let p = out.join("history.csv");
    let Ok(m) = std::fs::symlink_metadata(&p) else { return Ok(()) };
    crate::run::folder::own_file(out, "history.csv", &m)?;
    let f = std::fs::File::open(&p).map_err(|e| RunError::Io(format!("cannot read {}: {e}", p.display())))?;
    let mut lines = std::io::BufReader::new(f).lines();
    let header: String = std::iter::once("t".to_string()).chain(s.probes.iter().map(|p| p.name.clone())).collect::<Vec<_>>().join(",");
    let bad = |what: String| refuse(out, "history.csv", format!("{what}: it is another run's history"));
    match lines.next() {
        Some(Ok(h)) if h == header => {}
        _ => return Err(bad(format!("its header is not `{}`", crate::case::file::clip(&header)))),
    }
    for (i, (t, row)) in k.rows.iter().enumerate() {
        let Some(Ok(line)) = lines.next() else { break };
        let mut want = format!("{t:e}");
        for v in row {
            want.push_str(&format!(",{v:e}"));
        }
        if line != want {
            return Err(bad(format!("its row {} differs from the checkpoint's", i + 1)));
        }
    }
    Ok(())
}

/// Restores the checkpoint `k` into the open run, refusing a state that does not fit the case or
/// whose speeds exceed the blow-up bound. The folder is not touched.
pub fn restore(s: &Setup, run: &mut Run<'_>, k: &Checkpoint) -> Result<(), RunError> {
    let bad = |m: String| RunError::Input(InputError { location: FILE.into(), message: format!("{m}; refusing to resume (the folder is left as it is)") });
    run.stepper().restore(k.step, &k.state).map_err(|e| bad(format!("checkpoint does not fit the case: {e}")))?;
    let speed = run.stepper().speed_now();
    crate::run::guard::check_speed(s, speed, k.step).map_err(|why| bad(format!("checkpoint's state: {why}")))?;
    Ok(())
}

/// For `tsph resume DIR` of a folder without a checkpoint: the message that its run is complete
/// (its `summary.json` says `complete: true`: a complete run removes its checkpoint), or `None`
/// (a checkpoint is there, or the folder holds no complete run: the checkpoint's own error
/// says why).
pub fn completed(dir: &std::path::Path) -> Option<String> {
    if dir.join(FILE).exists() {
        return None;
    }
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    (v.get("complete")? == &serde_json::Value::Bool(true)).then(|| {
        format!(
            "{}: the run is complete (case `{}`, {} steps, summary.json says complete: true); nothing to resume",
            dir.display(),
            v.get("case").and_then(|c| c.as_str()).unwrap_or("?"),
            v.get("steps").and_then(|c| c.as_u64()).unwrap_or(0)
        )
    })
}
