//! Output folders: one run, one folder.
//!
//! A run takes an advisory lock on `DIR/tsph.lock` for as long as it runs (the operating system
//! releases it when the process ends, however it ends), so a second run into the same folder
//! fails at once. A lock file left by a run that was killed is not locked by anyone: it is stale,
//! and the next run takes it over.
//!
//! `tsph run` starts only in an empty (or new) folder. A folder that holds the outputs of an
//! earlier run is refused unless `--force` is given, which deletes those outputs first. Files that
//! tsph does not write (see [`is_output`]) are never deleted: a folder holding any is refused even
//! with `--force`.

use crate::case::file::InputError;
use crate::error::RunError;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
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
        if std::fs::symlink_metadata(&p).is_ok_and(|m| !m.file_type().is_file()) {
            return Err(input(dir, format!("{LOCK} is not a regular file (a link?); refusing to use this folder")));
        }
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&p)
            .map_err(|e| RunError::Io(format!("cannot open {}: {e}", p.display())))?;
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

/// `true` if `name`, an entry of an output folder's top level, is a file tsph writes there:
/// `history.csv`, `summary.json`, `fields.csv`, `checkpoint.bin`, `tsph.lock`, any `*.csv`,
/// `*.svg`, `*.pvd` or `*.part`. The folder `vtu/` is tsph's if it holds only `*.vtu` and
/// `*.vtu.part` files.
pub fn is_output(name: &str) -> bool {
    matches!(name, "summary.json" | "checkpoint.bin" | LOCK)
        || [".csv", ".svg", ".pvd", ".part"].iter().any(|e| name.ends_with(e))
}

/// The entries of `dir` that tsph wrote (other than the lock) and those it did not.
fn survey(dir: &Path) -> std::io::Result<(Vec<PathBuf>, Vec<String>)> {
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
                if v.file_type()?.is_file() && (n.ends_with(".vtu") || n.ends_with(".vtu.part")) {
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
        } else if !t.is_dir() && is_output(&name) {
            ours.push(e.path());
        } else {
            foreign.push(name);
        }
    }
    ours.sort();
    foreign.sort();
    Ok((ours, foreign))
}

fn list(names: &[String]) -> String {
    let mut s = names.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
    if names.len() > 5 {
        s.push_str(&format!(" and {} more", names.len() - 5));
    }
    s
}

/// Makes `dir` ready for a new run: empty it of a previous run's outputs if `force`, refuse it
/// otherwise; refuse it whatever `force` if it holds files tsph does not write.
pub fn claim(dir: &Path, force: bool) -> Result<(), RunError> {
    let (ours, foreign) = survey(dir).map_err(|e| RunError::Io(format!("cannot list {}: {e}", dir.display())))?;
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
pub fn prune(dir: &Path, keep: &[(f64, String)]) -> Result<(), RunError> {
    let (ours, _) = survey(dir).map_err(|e| RunError::Io(format!("cannot list {}: {e}", dir.display())))?;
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
