//! Output files, written under a temporary name and renamed when complete, so that a reader never
//! sees a half-written file under its final name.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

fn part(path: &Path) -> PathBuf {
    let mut p = path.as_os_str().to_owned();
    p.push(".part");
    PathBuf::from(p)
}

/// Writes `bytes` to `path` atomically (temporary file, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = part(path);
    {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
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
    pub fn create(path: &Path, names: &[&str]) -> std::io::Result<Self> {
        let tmp = part(path);
        let mut w = BufWriter::new(File::create(&tmp)?);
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
