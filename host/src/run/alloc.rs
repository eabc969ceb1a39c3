//! Memory: the core's workspaces sized for the case, allocation failure as an error.
//!
//! The core's storage has compile-time capacities. The host builds each method at two: the full
//! capacity ([`crate::case::limits::BAR_CAPACITY`], [`crate::case::limits::SPECIMEN_CAPACITY`], up to about
//! 0.9 GB of address space for the 2D f64 workspace) and a small one, [`SMALL`] particles and
//! [`SMALL_ENTRIES`] operator entries (about 40 MB in 2D f64), used whenever the case surely fits:
//! at most [`SMALL_ENTRIES`] / [`tsph::operator::MAX_LOCAL`] = 4096 particles per set (a target has
//! at most `MAX_LOCAL` neighbours). Both give the same bits: capacities change no arithmetic.
//!
//! Every allocation of a workspace or of the history goes through `try_*` and turns a refusal
//! (`ulimit -v`, an exhausted machine) into [`RunError::Io`] naming what and how much, exit code 1,
//! instead of the allocator's abort.

use crate::case::limits::SMALL_ENTRIES;
use crate::error::RunError;
use crate::case::setup::Setup;

/// `true` if the case surely fits the small workspaces.
pub fn fits_small(s: &Setup) -> bool {
    let (r, v) = s.geometry.counts_for(&s.method);
    r.max(v).saturating_mul(tsph::operator::MAX_LOCAL) <= SMALL_ENTRIES
}

fn refused(what: &str, bytes: usize) -> RunError {
    RunError::Io(format!(
        "out of memory: cannot allocate {:.1} MB for {what} (raise the memory limit or run a smaller case)",
        bytes as f64 / 1e6
    ))
}

/// A zeroed core storage type on the heap (`Workspace`, `FemWorkspace`, `NewmarkWorkspace`: the
/// all-zero value is an empty one), or an error naming what and how much if the memory is refused.
/// Safe: the core's `try_boxed_zeroed` allocates it zeroed in place. Pages the run never touches
/// are never committed.
pub fn try_zeroed<W: tsph::Zeroable>(what: &str) -> Result<Box<W>, RunError> {
    tsph::try_boxed_zeroed::<W>().ok_or_else(|| refused(what, std::mem::size_of::<W>()))
}

/// An empty history with room for the first rows (at most 65 536; it grows as the run goes, see
/// [`push_row`]): a long run does not reserve its whole history up front.
pub fn history<R>(steps: u64) -> Result<Vec<R>, RunError> {
    let mut v = Vec::new();
    let n = (steps.saturating_add(1)).min(1 << 16) as usize;
    v.try_reserve(n).map_err(|_| refused("the history", n * std::mem::size_of::<R>()))?;
    Ok(v)
}

/// Appends a row to the history, or an error if the memory for it is refused.
pub fn push_row<R>(v: &mut Vec<R>, row: R) -> Result<(), RunError> {
    if v.len() == v.capacity() {
        v.try_reserve(v.len().max(1))
            .map_err(|_| refused(&format!("the history ({} rows so far)", v.len()), v.len() * std::mem::size_of::<R>()))?;
    }
    v.push(row);
    Ok(())
}
