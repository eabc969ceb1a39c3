//! The executor of a step's loops over target particles.
//!
//! A step hands the executor its output arrays ([`Parts`]: one slice, or a tuple of slices of
//! equal length) and a closure that fills a contiguous range of targets and returns a value for
//! that range (the largest squared speed of the range, say). [`Serial`] calls the closure once on
//! everything; a host may split the range into chunks and run them in parallel (the host's
//! `parallel` feature does, on rayon). Each target's outputs are computed by the same code from
//! the same inputs whichever chunk it falls in, so results are bit-identical; the values of the
//! chunks are combined left to right with an exact, order-free operation (a maximum), and the
//! error returned is the one of the lowest chunk that failed, as in the serial loop.

use crate::error::Result;

/// Output arrays a step's loop writes, split alike at a target index.
pub trait Parts: Send + Sized {
    /// Number of targets.
    fn len(&self) -> usize;
    /// True when there is no target.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The targets `[0, mid)` and `[mid, len)` (`mid` is clamped to `len`).
    fn split_at(self, mid: usize) -> (Self, Self);
}

impl<A: Send> Parts for &mut [A] {
    fn len(&self) -> usize {
        <[A]>::len(self)
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let m = mid.min(<[A]>::len(self));
        self.split_at_mut(m)
    }
}

impl<P: Parts, Q: Parts> Parts for (P, Q) {
    fn len(&self) -> usize {
        self.0.len().min(self.1.len())
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split_at(mid);
        let (b0, b1) = self.1.split_at(mid);
        ((a0, b0), (a1, b1))
    }
}

impl<P: Parts, Q: Parts, R: Parts> Parts for (P, Q, R) {
    fn len(&self) -> usize {
        self.0.len().min(self.1.len()).min(self.2.len())
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split_at(mid);
        let (b0, b1) = self.1.split_at(mid);
        let (c0, c1) = self.2.split_at(mid);
        ((a0, b0, c0), (a1, b1, c1))
    }
}

/// Runs the loops of a step over target particles.
pub trait Exec: Sync {
    /// `f(offset, parts of the range)` over `parts`, in ranges of its choice; the values of the
    /// ranges are combined with `join` in increasing order of offset. The error is that of the
    /// lowest range that failed.
    ///
    /// # Errors
    ///
    /// The error of the lowest range for which `f` failed.
    fn run<P: Parts, V: Send, F: Fn(usize, P) -> Result<V> + Sync>(&self, parts: P, f: F, join: fn(V, V) -> V) -> Result<V>;
}

/// The serial executor: one range, in order.
#[derive(Debug, Clone, Copy, Default)]
pub struct Serial;

impl Exec for Serial {
    fn run<P: Parts, V: Send, F: Fn(usize, P) -> Result<V> + Sync>(&self, parts: P, f: F, _join: fn(V, V) -> V) -> Result<V> {
        f(0, parts)
    }
}

/// Combines the results of two adjacent ranges, left first: the left error wins.
///
/// # Errors
///
/// The left error if `left` failed, else the right one if `right` failed.
pub fn join_results<V>(left: Result<V>, right: Result<V>, join: fn(V, V) -> V) -> Result<V> {
    match (left, right) {
        (Err(e), _) => Err(e),
        (Ok(_), Err(e)) => Err(e),
        (Ok(a), Ok(b)) => Ok(join(a, b)),
    }
}
