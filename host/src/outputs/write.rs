//! Output files, written under a temporary name and renamed when complete, so that a reader never
//! sees a half-written file under its final name.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes one line to `w`, ignoring a failure (a closed pipe): see [`say!`](crate::say).
pub fn line(w: &mut dyn Write, args: std::fmt::Arguments<'_>) {
    let _ = w.write_fmt(args).and_then(|()| w.write_all(b"\n"));
}

fn part(path: &Path) -> PathBuf {
    let mut p = path.as_os_str().to_owned();
    p.push(".part");
    PathBuf::from(p)
}

/// Creates `path.part` exclusively: a `.part` file left by a killed run (or a link planted in its
/// place) is removed first, never written through, and the new one is created with `O_EXCL`, so
/// the write never follows a link to a file outside the folder.
fn create_part(path: &Path) -> std::io::Result<(File, PathBuf)> {
    let tmp = part(path);
    match std::fs::remove_file(&tmp) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    let f = std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp)?;
    Ok((f, tmp))
}

/// Writes `bytes` to `path` atomically (temporary file, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    // A test hook that simulates a full disk when writing the file of this name
    // (`TSPH_TEST_FAIL_WRITE=NAME`), or from its `N`-th write on (`NAME@N`, from 1).
    if let Ok(hook) = std::env::var("TSPH_TEST_FAIL_WRITE") {
        static WRITES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let (name, from) = match hook.split_once('@') {
            Some((n, k)) => (n.to_string(), k.parse().unwrap_or(1)),
            None => (hook, 1),
        };
        if path.file_name().is_some_and(|n| n.to_string_lossy() == name) && WRITES.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1 >= from {
            return Err(std::io::Error::new(std::io::ErrorKind::StorageFull, "no space left on device (injected)"));
        }
    }
    let (mut f, tmp) = create_part(path)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    drop(f);
    std::fs::rename(&tmp, path)
}

/// Replaces the contents of the existing regular file `path` in place (truncated, then
/// written): for the one file that must say why a run failed when the disk is too full to
/// create a new one. A link, or a file with another name (a hard link), is not written.
pub fn overwrite(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::os::unix::fs::MetadataExt;
    let m = std::fs::symlink_metadata(path)?;
    if !m.file_type().is_file() || m.nlink() > 1 {
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file of its own"));
    }
    let mut f = std::fs::OpenOptions::new().write(true).open(path)?;
    let o = f.metadata()?;
    if (o.dev(), o.ino()) != (m.dev(), m.ino()) {
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, "replaced while opened"));
    }
    f.set_len(0)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// Streams `history.csv`: a header `t,<probe>,...`, then one row per step; values in SI units,
/// printed as the shortest decimal that reads back to the same `f64`.
pub struct HistoryWriter {
    w: BufWriter<File>,
    tmp: PathBuf,
    path: PathBuf,
}

impl HistoryWriter {
    /// Opens `path.part` and writes the header.
    /// Refuses (`InvalidInput`) a name a CSV header cannot hold unquoted: empty, or with a comma,
    /// a quote or a control character.
    pub fn create(path: &Path, names: &[&str]) -> std::io::Result<Self> {
        if let Some(n) = names.iter().find(|n| n.is_empty() || n.contains(|c: char| c == ',' || c == '"' || c.is_control())) {
            return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, format!("column name {n:?} cannot be written to a CSV header")));
        }
        let (f, tmp) = create_part(path)?;
        let mut w = BufWriter::new(f);
        write!(w, "t")?;
        for n in names {
            write!(w, ",{n}")?;
        }
        writeln!(w)?;
        Ok(HistoryWriter {
            w,
            tmp,
            path: path.to_path_buf(),
        })
    }

    /// Appends one row.
    pub fn row(&mut self, t: f64, values: &[f64]) -> std::io::Result<()> {
        write!(self.w, "{t:e}")?;
        for v in values {
            write!(self.w, ",{v:e}")?;
        }
        writeln!(self.w)
    }

    /// Flushes and renames to the final name.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.w.flush()?;
        self.w.get_ref().sync_all()?;
        std::fs::rename(&self.tmp, &self.path)
    }
}
