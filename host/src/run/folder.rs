//! Output folders: one run, one folder.
//!
//! A run takes an advisory lock on `DIR/tsph.lock` for as long as it runs (the operating system
//! releases it when the process ends, however it ends), so a second run into the same folder
//! fails at once. A lock file left by a run that was killed is not locked by anyone: it is stale,
//! and the next run takes it over.
//!
//! `tsph run` starts only in an empty (or new) folder. A folder that holds the outputs of an
//! earlier run is refused unless `--force` is given, which deletes those outputs first. Which
//! files are a run's is recorded in its `summary.json` (`files`, and the case name its snapshots
//! `vtu/<case>_NNNNNN.vtu` carry), never judged by a file's extension (except in a folder of a
//! tsph that did not record them, see [`is_output`]). Other files are never deleted: a folder
//! holding any is refused even with `--force`.
//!
//! Every file a run opens in place (the lock; the summary on a full disk) is checked to be a
//! regular file with no other name: a link, a FIFO, a device or a hard link is refused.

use crate::case::file::InputError;
use crate::case::setup::Setup;
use crate::outputs::kind::OutputSet;
use crate::error::RunError;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::os::unix::fs::{FileTypeExt, MetadataExt};
use std::path::{Path, PathBuf};

/// Name of the lock file inside the output folder.
pub const LOCK: &str = "tsph.lock";

fn input(dir: &Path, message: String) -> RunError {
    RunError::Input(InputError {
        location: dir.display().to_string(),
        message,
    })
}

/// The lock on an output folder, held until dropped (or the process ends). The lock file holds
/// `pid N` while a run holds it and is emptied when the run ends normally: a lock file that is
/// not empty and not locked was left by a run that was killed (stale).
#[derive(Debug)]
pub struct Lock {
    file: File,
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = self.file.set_len(0);
    }
}

impl Lock {
    /// Creates `dir` if needed and locks it. A folder locked by another process is refused
    /// (exit code 2) with that process's id; a stale lock is taken over.
    pub fn acquire(dir: &Path, watch: &mut dyn crate::run::watch::Watch) -> Result<Lock, RunError> {
        std::fs::create_dir_all(dir).map_err(crate::error::io(dir))?;
        let p = dir.join(LOCK);
        let before_open = std::fs::symlink_metadata(&p).ok();
        if let Some(m) = &before_open {
            own_file(dir, LOCK, m)?;
        }
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&p)
            .map_err(|e| RunError::Io(format!("cannot open {}: {e}", p.display())))?;
        // The file opened is the one checked (not a link or a hard link swapped in since).
        let opened = f.metadata().map_err(|e| RunError::Io(format!("cannot read {}: {e}", p.display())))?;
        own_file(dir, LOCK, &opened)?;
        if before_open.is_some_and(|m| (m.dev(), m.ino()) != (opened.dev(), opened.ino())) {
            return Err(input(dir, format!("{LOCK} was replaced while it was opened; refusing to use this folder")));
        }
        let mut before = String::new();
        let _ = f.read_to_string(&mut before);
        let holder = before.split_whitespace().nth(1).unwrap_or("?").to_string();
        match f.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(input(
                    dir,
                    format!("the folder is in use by another tsph run (pid {holder}); wait for it to end or choose another --out"),
                ))
            }
            Err(TryLockError::Error(e)) => return Err(RunError::Io(format!("cannot lock {}: {e}", p.display()))),
        }
        if !before.trim().is_empty() {
            watch.note(&format!("note: {}: taking over a stale lock (pid {holder} ended without releasing it)", p.display()));
        }
        let _ = f.set_len(0);
        let _ = f.seek(SeekFrom::Start(0));
        let _ = writeln!(f, "pid {}", std::process::id());
        let _ = f.flush();
        Ok(Lock { file: f })
    }
}

/// Every file a run of `s` may write at its folder's top level (the VTU snapshots aside:
/// `vtu/<case>_NNNNNN.vtu`), recorded in its summary as `files`.
pub fn run_files(s: &Setup) -> Vec<String> {
    let mut v: Vec<String> = ["summary.json", "history.csv", crate::run::checkpoint::FILE, "energy.csv", "fields.csv"]
        .iter()
        .map(|f| f.to_string())
        .collect();
    v.extend(expected_outputs(s));
    v.push(format!("{}.pvd", s.name));
    v.sort();
    v.dedup();
    v
}

/// The outputs a complete run of `s` leaves in its folder.
pub fn expected_outputs(s: &Setup) -> Vec<String> {
    let mut v = vec!["history.csv".to_string()];
    v.extend(s.probes.iter().map(|p| format!("{}.svg", p.name)));
    v.extend(OutputSet::of(s).expected(s));
    v
}

/// The file name of the VTU snapshot at `step`, relative to the output folder.
pub fn vtu_name(s: &Setup, step: u64) -> String {
    format!("vtu/{}_{:06}.vtu", s.name, step)
}

/// Refuses `dir` if it is a symbolic link or not a directory: for the folders a command makes
/// inside the one it is given (`tsph paper`'s `runs/` and run folders), which it writes into,
/// never through a link planted in their place.
pub fn real_dir(dir: &Path) -> Result<(), RunError> {
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() => Err(input(dir, "is a symbolic link; refusing to write through it (give the folder it points to)".into())),
        Ok(m) if !m.is_dir() => Err(input(dir, "is not a directory".into())),
        _ => Ok(()),
    }
}

/// Refuses the entry `name` of `dir` (as `m` describes it, not following links) unless it is a
/// regular file with no other name: a symbolic link, a FIFO, a device, a socket or a hard link to
/// another file (`nlink > 1`) would make a write or a truncation change a file outside the folder.
pub fn own_file(dir: &Path, name: &str, m: &std::fs::Metadata) -> Result<(), RunError> {
    let t = m.file_type();
    let what = if t.is_symlink() {
        "a symbolic link"
    } else if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else if t.is_socket() {
        "a socket"
    } else if m.nlink() > 1 {
        "a hard link to another file (it has more than one name)"
    } else {
        return Ok(());
    };
    Err(input(dir, format!("{name} is {what}, not a file of its own; refusing to write to it (remove it or choose another --out)")))
}

/// `true` if `name`, an entry of an output folder's top level, is a file tsph writes there by the
/// rule of the tsph versions whose summaries did not record their files: `history.csv`,
/// `summary.json`, `fields.csv`, `checkpoint.bin`, `tsph.lock`, any `*.csv`, `*.svg`, `*.pvd` or
/// `*.part`. The folder `vtu/` is tsph's if it holds only `*.vtu` and `*.vtu.part` files.
pub fn is_output(name: &str) -> bool {
    matches!(name, "summary.json" | "checkpoint.bin" | LOCK)
        || [".csv", ".svg", ".pvd", ".part"].iter().any(|e| name.ends_with(e))
}

/// What the runs of a folder wrote, as a run's summary records it (`files`) and its case name
/// tells (its snapshots are `vtu/<case>_NNNNNN.vtu`).
enum Record {
    /// A run of this case with these top-level files.
    Run { case: String, files: Vec<String> },
    /// A summary of an older tsph, without `files`: judged by names ([`is_output`]).
    Names,
    /// No summary: nothing but the lock, a checkpoint and the `.part` files of the summary, the
    /// checkpoint and `history.csv` (a run killed as it began) is tsph's.
    Nothing,
}

impl Record {
    /// The record of a run of `s`.
    fn of(s: &Setup) -> Record {
        Record::Run { case: s.name.clone(), files: run_files(s) }
    }

    /// The record in `dir/summary.json`.
    fn read(dir: &Path) -> Record {
        let p = dir.join("summary.json");
        if std::fs::symlink_metadata(&p).is_err() {
            return Record::Nothing;
        }
        let v: Option<serde_json::Value> = crate::case::file::read_regular(&p, 64 << 20).ok().and_then(|b| serde_json::from_slice(&b).ok());
        let Some(v) = v else { return Record::Nothing };
        let case = v.get("case").and_then(|c| c.as_str()).unwrap_or("").to_string();
        match v.get("files").and_then(|f| f.as_array()) {
            Some(a) => Record::Run { case, files: a.iter().filter_map(|f| f.as_str().map(String::from)).collect() },
            None => Record::Names,
        }
    }

    /// `true` if the top-level file `name` is one the record's run writes.
    fn top(&self, name: &str) -> bool {
        let base = name.strip_suffix(".part").unwrap_or(name);
        if matches!(name, "summary.json" | "checkpoint.bin" | LOCK) || (base != name && matches!(base, "summary.json" | "checkpoint.bin" | "history.csv")) {
            return true;
        }
        match self {
            Record::Run { files, .. } => files.iter().any(|f| f == base),
            Record::Names => is_output(name),
            Record::Nothing => false,
        }
    }

    /// `true` if `vtu/name` is a snapshot the record's run writes.
    fn vtu(&self, name: &str) -> bool {
        let base = name.strip_suffix(".part").unwrap_or(name);
        match self {
            Record::Run { case, .. } => base
                .strip_prefix(case.as_str())
                .and_then(|r| r.strip_prefix('_'))
                .and_then(|r| r.strip_suffix(".vtu"))
                .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit())),
            Record::Names => base.ends_with(".vtu"),
            Record::Nothing => false,
        }
    }
}

/// The entries of `dir` that tsph wrote (by `record`; other than the lock) and those it did not.
fn survey(dir: &Path, record: &Record) -> std::io::Result<(Vec<PathBuf>, Vec<String>)> {
    let (mut ours, mut foreign) = (Vec::new(), Vec::new());
    let rd = match std::fs::read_dir(dir) {
        Ok(rd) => rd,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((ours, foreign)),
        Err(e) => return Err(e),
    };
    for e in rd {
        let e = e?;
        let name = e.file_name().to_string_lossy().into_owned();
        let t = e.file_type()?;
        if name == LOCK {
            continue;
        }
        if t.is_dir() && name == "vtu" {
            let mut all = true;
            let mut files = Vec::new();
            for v in std::fs::read_dir(e.path())? {
                let v = v?;
                let n = v.file_name().to_string_lossy().into_owned();
                if v.file_type()?.is_file() && record.vtu(&n) {
                    files.push(v.path());
                } else {
                    all = false;
                    foreign.push(format!("vtu/{n}"));
                }
            }
            if all {
                ours.extend(files);
                ours.push(e.path());
            }
        } else if (t.is_file() || t.is_symlink()) && record.top(&name) {
            ours.push(e.path());
        } else {
            foreign.push(name);
        }
    }
    ours.sort();
    foreign.sort();
    Ok((ours, foreign))
}

/// The entries of `dir` that a run of `s` does not write.
pub fn foreign_to(dir: &Path, s: &Setup) -> std::io::Result<Vec<String>> {
    survey(dir, &Record::of(s)).map(|(_, f)| f)
}

/// Up to five names, joined, and how many more.
pub fn list(names: &[String]) -> String {
    let mut s = names.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
    if names.len() > 5 {
        s.push_str(&format!(" and {} more", names.len() - 5));
    }
    s
}

/// Makes `dir` ready for a new run: empty it of a previous run's outputs if `force`, refuse it
/// otherwise; refuse it whatever `force` if it holds files tsph does not write.
pub fn claim(dir: &Path, force: bool) -> Result<(), RunError> {
    let (ours, foreign) = survey(dir, &Record::read(dir)).map_err(|e| RunError::Io(format!("cannot list {}: {e}", dir.display())))?;
    if !foreign.is_empty() {
        return Err(input(
            dir,
            format!(
                "the folder holds files tsph did not write ({}); choose an empty or new --out (tsph never deletes them, even with --force)",
                list(&foreign)
            ),
        ));
    }
    if ours.is_empty() {
        return Ok(());
    }
    if !force {
        let names: Vec<String> = ours
            .iter()
            .filter_map(|p| p.strip_prefix(dir).ok())
            .map(|p| p.display().to_string())
            .filter(|n| !n.starts_with("vtu/"))
            .collect();
        return Err(input(
            dir,
            format!(
                "the folder holds the outputs of another run ({}); choose another --out, give --force to replace them, or `tsph resume` to continue that run",
                list(&names)
            ),
        ));
    }
    // Files first (the summary first of all: it is the first thing invalidated), then `vtu/`.
    let mut ours = ours;
    ours.sort_by_key(|p| (p.file_name().is_none_or(|n| n != "summary.json"), p.is_dir()));
    for p in &ours {
        let r = if std::fs::symlink_metadata(p).is_ok_and(|m| m.is_dir()) {
            std::fs::remove_dir(p)
        } else {
            std::fs::remove_file(p)
        };
        r.map_err(|e| RunError::Io(format!("cannot remove {}: {e}", p.display())))?;
    }
    Ok(())
}

/// Before a resume: deletes the VTU snapshots (and any `.part` file) the checkpoint does not
/// list, written after it by the run that was stopped; the resumed run writes them again.
pub fn prune(dir: &Path, s: &Setup, keep: &[(f64, String)]) -> Result<(), RunError> {
    let (ours, _) = survey(dir, &Record::of(s)).map_err(|e| RunError::Io(format!("cannot list {}: {e}", dir.display())))?;
    for p in ours {
        let Ok(rel) = p.strip_prefix(dir) else { continue };
        let rel = rel.to_string_lossy().into_owned();
        let stale = rel.ends_with(".part") || (rel.starts_with("vtu/") && !keep.iter().any(|(_, n)| *n == rel));
        if stale && !p.is_dir() {
            std::fs::remove_file(&p).map_err(|e| RunError::Io(format!("cannot remove {}: {e}", p.display())))?;
        }
    }
    Ok(())
}

/// After a run refused its input before computing anything: removes what it wrote (the
/// placeholder summary, `.part` files, the lock) and the folder itself if the run created it, so a
/// failing command leaves no empty folder behind.
pub fn discard(dir: &Path, lock: Lock, created: bool) {
    let _ = claim(dir, true);
    drop(lock);
    let _ = std::fs::remove_file(dir.join(LOCK));
    if created {
        let _ = std::fs::remove_dir(dir);
    }
}
