//! Workspaces on the heap, zeroed in place (feature `alloc`).
//!
//! `Box::new(Workspace::new())` builds the workspace on the stack and then moves it: for a large
//! problem (a 201 x 401 specimen's workspace is about 53 MB) that overflows the stack, in debug and
//! release builds alike. The functions here allocate zeroed memory directly on the heap, without
//! `unsafe` in the caller: every workspace type is [`Zeroable`] (it holds only integers and
//! floats, checked at compile time by the derive), so the all-zero bit pattern is a valid, empty
//! workspace. On a host with lazy zero pages, the pages a small run never touches are never
//! committed.

extern crate alloc;

use alloc::boxed::Box;

use crate::fem::newmark::NewmarkWorkspace;
use crate::workspace::{FemWorkspace, Workspace};
use crate::Real;
use bytemuck::Zeroable;

/// A zeroed `W` allocated directly on the heap (never on the stack): for the core's storage
/// types, [`Workspace`], [`FemWorkspace`] and [`NewmarkWorkspace`], an empty value.
///
/// Allocation failure aborts, as for any `Box` (the global allocator's error handler).
pub fn boxed_zeroed<W: Zeroable>() -> Box<W> {
    bytemuck::zeroed_box()
}

/// [`boxed_zeroed`], or `None` if the allocator refuses the memory (a memory limit, an exhausted
/// machine) instead of aborting: for hosts that turn that into an error message.
pub fn try_boxed_zeroed<W: Zeroable>() -> Option<Box<W>> {
    bytemuck::allocation::try_zeroed_box().ok()
}

impl<T: Real, const D: usize, const N: usize, const E: usize, const L: usize> Workspace<T, D, N, E, L> {
    /// An empty workspace on the heap, allocated zeroed in place: safe for any capacity.
    ///
    /// # Examples
    ///
    /// A workspace for the 201 x 401 specimen: 80 601 particles, four neighbour pairs per
    /// particle and operator, about 53 MB (on the stack it would overflow):
    ///
    /// ```
    /// use tsph::{workspace_bytes, Workspace};
    ///
    /// type Big = Workspace<f64, 2, 80_601, 322_404>;
    /// let ws = Big::boxed();
    /// assert_eq!(core::mem::size_of_val(&*ws), workspace_bytes::<f64, 2>(80_601, 322_404));
    /// ```
    pub fn boxed() -> Box<Self> {
        boxed_zeroed()
    }
}

impl<T: Real, const N: usize, const E: usize> FemWorkspace<T, N, E> {
    /// An empty consistent-mass storage on the heap, allocated zeroed in place.
    pub fn boxed() -> Box<Self> {
        boxed_zeroed()
    }
}

impl<T: Real, const N: usize> NewmarkWorkspace<T, N> {
    /// An empty Newmark storage on the heap, allocated zeroed in place.
    pub fn boxed() -> Box<Self> {
        boxed_zeroed()
    }
}
