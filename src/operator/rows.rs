//! The step's operators stored once per row class.
//!
//! On a lattice most targets of an operator are translates of each other: their neighbours sit at
//! the same offsets and, since the weights are formed from exact lattice offsets
//! ([`crate::operator::At`]), their weights are the same numbers to the bit. [`Rows`] keeps each
//! distinct row once, as a **class** (neighbour offsets from the row's first neighbour, the
//! weights, and for a gradient the own weight), and per target only its class and its **base**
//! (the index of its first neighbour): neighbour `p` of target `t` is `base[t] + offset[p]`. The
//! interior of the lattice is then one class per lattice line kind (a fixed stencil), each kind of
//! boundary or corner row another, and a row that is unique keeps a class of its own (the general
//! path). The weights are those [`crate::operator::interpolation_weights`] and
//! [`crate::operator::gradient_weights`] compute, in the same neighbour order, so a step over
//! [`Rows`] sums the same numbers in the same order as one over a
//! [`Stencil`](crate::operator::Stencil): bit-identical results, from a few kilobytes of weights
//! that stay in cache instead of a stream of indices and weights per neighbour pair.
//!
//! A new row is compared with the class of the previous target and of the one before, bit for bit
//! (`0.0` and `-0.0` differ); a row equal to an older class gets a new class (correct, only less compact: a 2D
//! lattice gets a few classes per lattice line, still a few thousand entries where the pairs
//! number millions). That rule needs only the two previous rows, so
//! [`crate::Problem::requirements`] counts the class entries exactly without storing them
//! (`counts_for`). Two consecutive targets are "shifted copies" (the lane groups of
//! `lanes.rs`) exactly when they share a class and their bases differ by one.
//!
//! **Capacity.** `E` is the number of class entries (and at least the number of classes) the
//! largest operator needs, not its neighbour pairs: on the shipped lattices a few dozen to a few
//! thousand.

use crate::error::{Error, Result, Set};
use crate::operator::kernel::KernelShape;
use crate::domain::lattice::Lattice;
use crate::operator::{fits, gradient_rows, interpolation_rows, targets, Gradient, Interpolation, MAX_LOCAL};

/// What [`Error::Capacity`] calls the class entries of an operator.
pub const CLASS_ENTRIES: &str = "operator class entries";
use crate::Real;

/// Equality to the bit, for weights and own weights.
pub trait Same: Copy {
    /// True when `self` and `o` are the same bits.
    fn same(&self, o: &Self) -> bool;
}

impl Same for () {
    #[inline]
    fn same(&self, _: &Self) -> bool {
        true
    }
}

impl<T: Real> Same for T {
    #[inline]
    fn same(&self, o: &Self) -> bool {
        // Exact for f32 too: the widening is exact.
        self.f64().to_bits() == o.f64().to_bits()
    }
}

impl<T: Real, const D: usize> Same for [T; D] {
    #[inline]
    fn same(&self, o: &Self) -> bool {
        self.iter().zip(o.iter()).all(|(a, b)| a.same(b))
    }
}

/// One target's row: its base, its class's offsets and weights, and the class's own weight.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a, W, O> {
    /// Index of the first neighbour; neighbour `p` is `base + offsets[p]` (wrapping).
    pub base: u32,
    /// Offsets of the neighbours from `base`, in the order of the weights' computation.
    pub offsets: &'a [u32],
    /// One weight per neighbour.
    pub weights: &'a [W],
    /// The own weight (a gradient's `-sum_j g_ij`; `()` for an interpolation).
    pub own: O,
}

impl<W: Copy, O: Copy> Row<'_, W, O> {
    /// The row moved by `by` source indices (the row of the target `by` further along a run of
    /// shifted copies, [`Rows::shifted`]).
    #[inline(always)]
    pub fn moved(&self, by: u32) -> Self {
        Row { base: self.base.wrapping_add(by), ..*self }
    }

    /// Neighbour indices with their weights, in stored order.
    #[inline(always)]
    pub fn pairs(&self) -> impl Iterator<Item = (usize, W)> + '_ {
        let b = self.base;
        self.offsets.iter().zip(self.weights.iter()).map(move |(&o, &w)| (b.wrapping_add(o) as usize, w))
    }
}

/// An operator as row classes: `N` targets, `E` class entries (and at most `E` classes).
///
/// Size: `8 N + (8 + size_of::<O>() + size_of::<W>()) E + size_of::<O>()` bytes plus five words
/// and one `u32`, rounded up to a word.
#[derive(Debug, Clone, bytemuck::Zeroable)]
pub struct Rows<W: Copy, O: Copy, const N: usize, const E: usize> {
    targets: usize,
    classes: usize,
    /// Class entries stored.
    entries: usize,
    /// Entries of the row being filled (written after `entries` while they fit).
    pending: usize,
    /// Neighbour pairs of all targets.
    pairs: usize,
    /// The row being filled equals the previous target's class so far; its first neighbour.
    /// ... and the class of the target before it.
    matching: [bool; 2],
    pending_base: u32,
    /// A class did not fit: from then on every row counts as a new class (an upper bound).
    overflowed: bool,
    /// The zero own weight (of an out-of-range row).
    zero: O,
    class: [u32; N],
    base: [u32; N],
    /// Per class, the end of its entries.
    end: [u32; E],
    /// Per class, its own weight.
    own: [O; E],
    offset: [u32; E],
    weight: [W; E],
}

impl<W: Same, O: Same, const N: usize, const E: usize> Rows<W, O, N, E> {
    /// An empty operator; `zw` and `zo` fill the weight arrays.
    pub const fn new(zw: W, zo: O) -> Self {
        Rows {
            targets: 0,
            classes: 0,
            entries: 0,
            pending: 0,
            pairs: 0,
            matching: [true; 2],
            pending_base: 0,
            overflowed: false,
            zero: zo,
            class: [0; N],
            base: [0; N],
            end: [0; E],
            own: [zo; E],
            offset: [0; E],
            weight: [zw; E],
        }
    }

    /// Empties the operator (capacity unchanged).
    pub fn reset(&mut self) {
        self.targets = 0;
        self.classes = 0;
        self.entries = 0;
        self.pending = 0;
        self.pairs = 0;
        self.matching = [true; 2];
        self.overflowed = false;
    }

    /// Number of targets.
    pub fn targets(&self) -> usize {
        self.targets
    }

    /// Neighbour pairs of all targets (what a per-pair stencil would store).
    pub fn pairs(&self) -> usize {
        self.pairs
    }

    /// Number of classes.
    pub fn classes(&self) -> usize {
        self.classes
    }

    /// Class entries stored.
    pub fn entries(&self) -> usize {
        self.entries
    }

    /// The capacity `E` this operator needs: its class entries, and at least its classes.
    pub fn needed(&self) -> usize {
        self.entries.max(self.classes)
    }

    /// Appends neighbour `j` with weight `w` to the current row.
    ///
    /// # Errors
    ///
    /// None: an entry that does not fit is counted, and [`Rows::finish`] reports the capacity
    /// error with the number of entries needed.
    pub fn push_entry(&mut self, j: usize, w: W) -> Result<()> {
        let p = self.pending;
        if p == 0 {
            self.pending_base = j as u32;
        }
        let off = (j as u32).wrapping_sub(self.pending_base);
        for back in 0..2 {
            if self.matching[back] {
                // Entry p of the class of target t - 1 - back.
                let prev = self.targets.checked_sub(1 + back).and_then(|t| self.class.get(t)).map(|&c| self.span(c as usize));
                self.matching[back] = match prev {
                    Some((a, b)) if a + p < b => {
                        self.offset.get(a + p) == Some(&off) && self.weight.get(a + p).is_some_and(|x| x.same(&w))
                    }
                    _ => false,
                };
            }
        }
        let e = self.entries + p;
        if let (Some(ix), Some(wx)) = (self.offset.get_mut(e), self.weight.get_mut(e)) {
            *ix = off;
            *wx = w;
        }
        self.pending = p + 1;
        Ok(())
    }

    /// Closes the current row with own weight `own`: it joins the previous target's class if
    /// equal to the bit (offsets, weights, own weight), else the class of the target before
    /// (rows that alternate, like the up and down triangles of Taylor-Galerkin), else it becomes a
    /// new class.
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] if the operator already holds `N` rows.
    pub fn end_row(&mut self, own: O) -> Result<()> {
        let t = self.targets;
        if t >= N {
            return Err(Error::Capacity {
                what: "operator targets",
                needed: t + 1,
                capacity: N,
            });
        }
        let n = self.pending;
        let base = if n == 0 { 0 } else { self.pending_base };
        self.pending = 0;
        self.pairs += n;
        // The class of target t - 1, else that of t - 2, if the row equals it.
        let mut found = None;
        for back in 0..2 {
            let prev = t.checked_sub(1 + back).and_then(|p| self.class.get(p)).map(|&c| c as usize);
            let same = self.matching[back]
                && !self.overflowed
                && prev.is_some_and(|c| {
                    let (a, b) = self.span(c);
                    b - a == n && self.own.get(c).is_some_and(|o| o.same(&own)) && self.stored(c)
                });
            if same && found.is_none() {
                found = prev;
            }
        }
        self.matching = [true; 2];
        let c = match found {
            Some(c) => c,
            None => {
                let c = self.classes;
                let fits = self.entries + n <= E && c < E;
                if let (true, Some(e), Some(o)) = (fits, self.end.get_mut(c), self.own.get_mut(c)) {
                    *e = (self.entries + n) as u32;
                    *o = own;
                } else {
                    self.overflowed = true;
                }
                self.classes = c + 1;
                self.entries += n;
                c
            }
        };
        if let (Some(k), Some(b)) = (self.class.get_mut(t), self.base.get_mut(t)) {
            *k = c as u32;
            *b = base;
        }
        self.targets = t + 1;
        Ok(())
    }

    /// True when class `c` is stored (before any overflow, every class is).
    fn stored(&self, c: usize) -> bool {
        c < self.classes.min(E)
    }

    /// Entries of class `c`.
    #[inline(always)]
    fn span(&self, c: usize) -> (usize, usize) {
        let a = if c == 0 { 0 } else { self.end.get(c - 1).copied().unwrap_or(0) as usize };
        let b = self.end.get(c).copied().unwrap_or(0) as usize;
        (a, b.max(a))
    }

    /// `Ok` if the classes fit the capacity `E` ([`Rows::needed`]), else the capacity error with
    /// the number needed.
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] (operator class entries) when the classes need more than `E`.
    pub fn finish(&self) -> Result<()> {
        fits::<E>(CLASS_ENTRIES, self.needed())
    }

    /// Row of target `t` (empty if out of range).
    #[inline(always)]
    pub fn row(&self, t: usize) -> Row<'_, W, O> {
        let c = self.class.get(t).copied().unwrap_or(u32::MAX) as usize;
        let (a, b) = self.span(c);
        match (self.offset.get(a..b), self.weight.get(a..b), self.own.get(c), self.base.get(t)) {
            (Some(offsets), Some(weights), Some(&own), Some(&base)) => Row { base, offsets, weights, own },
            _ => Row {
                base: 0,
                offsets: &[],
                weights: &[],
                own: self.zero,
            },
        }
    }

    /// True when target `t`'s row is target `t - 1`'s moved by one source index (the same class,
    /// the base one higher, at least one neighbour).
    pub fn shifted(&self, t: usize) -> bool {
        if t == 0 || t >= self.targets {
            return false;
        }
        match (self.class.get(t - 1), self.class.get(t), self.base.get(t - 1), self.base.get(t)) {
            (Some(&c0), Some(&c1), Some(&b0), Some(&b1)) => {
                let (a, b) = self.span(c1 as usize);
                c0 == c1 && b > a && b0.checked_add(1) == Some(b1)
            }
            _ => false,
        }
    }

    /// Largest number of neighbours of one target.
    pub fn max_row(&self) -> usize {
        (0..self.classes).map(|c| self.span(c)).map(|(a, b)| b - a).max().unwrap_or(0)
    }
}

/// Interpolation from one particle set to another, as row classes.
pub type InterpRows<T, const N: usize, const E: usize> = Rows<T, (), N, E>;
/// Gradient from one particle set to another, as row classes (own weight per class).
pub type GradRows<T, const D: usize, const N: usize, const E: usize> = Rows<[T; D], [T; D], N, E>;


/// A visitor of an operator's rows: `row(own weight, neighbour weights)`, target by target.
type Visit<'a, W, O> = &'a mut dyn FnMut(O, &[(u32, W)]) -> Result<()>;

impl<W: Same, O: Same, const N: usize, const E: usize> Rows<W, O, N, E> {
    /// Stores the rows `rows(n, row)` passes to `row` for the first `n` of `len` targets; if their
    /// classes do not fit `E`, the capacity error states the exact `E` they need.
    fn store(&mut self, len: usize, rows: impl Fn(usize, Visit<'_, W, O>) -> Result<()>) -> Result<()> {
        let n = targets::<N>(len)?;
        self.reset();
        rows(n, &mut |own, w| {
            for &(j, wj) in w {
                self.push_entry(j as usize, wj)?;
            }
            self.end_row(own)
        })?;
        if self.finish().is_err() {
            return fits::<E>(CLASS_ENTRIES, Self::count(len, rows)?.1);
        }
        Ok(())
    }

    /// The neighbour pairs and the capacity `E` of the rows of [`Rows::store`], without storing
    /// them.
    fn count(len: usize, rows: impl Fn(usize, Visit<'_, W, O>) -> Result<()>) -> Result<(usize, usize)> {
        let mut count = Count::<W, O>::new();
        rows(len, &mut |own, w| {
            count.row(w, own);
            Ok(())
        })?;
        Ok((count.pairs, count.needed()))
    }
}

impl<T: Real, const N: usize, const E: usize> InterpRows<T, N, E> {
    /// The weights of [`crate::operator::InterpolationOp::build`] (the same calls, target by
    /// target), stored as row classes.
    ///
    /// # Errors
    ///
    /// As [`crate::operator::InterpolationOp::build`], the entries counted as class entries.
    pub fn build<const D: usize>(&mut self, lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Interpolation) -> Result<()> {
        self.build_mirrored(lat, src, dst, h0, form, KernelShape::Radial, |_| 0)
    }

    /// [`crate::operator::InterpolationOp::build_mirrored`]'s weights (kernel `shape`, target `i`
    /// on the symmetry planes `mirror(i)`), stored as row classes.
    ///
    /// # Errors
    ///
    /// As [`InterpRows::build`].
    #[allow(clippy::too_many_arguments)]
    pub fn build_mirrored<const D: usize>(&mut self, lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Interpolation, shape: KernelShape, mirror: impl Fn(usize) -> u8) -> Result<()> {
        self.store(lat.len(dst), |n, row| interpolation_rows(lat, (src, dst, n), h0, form, shape, &mirror, |_, w| row((), w)))
    }

    /// The neighbour pairs and the capacity `E` [`Rows::build`] needs for these arguments,
    /// without storing anything (the same weights are computed, so this costs as much as the
    /// build).
    ///
    /// # Errors
    ///
    /// As [`crate::operator::InterpolationOp::entries_for`].
    pub fn counts_for<const D: usize>(lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Interpolation) -> Result<(usize, usize)> {
        Self::counts_for_mirrored(lat, src, dst, h0, form, KernelShape::Radial, |_| 0)
    }

    /// [`InterpRows::counts_for`] of [`InterpRows::build_mirrored`].
    ///
    /// # Errors
    ///
    /// As [`InterpRows::counts_for`].
    pub fn counts_for_mirrored<const D: usize>(lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Interpolation, shape: KernelShape, mirror: impl Fn(usize) -> u8) -> Result<(usize, usize)> {
        Self::count(lat.len(dst), |n, row| interpolation_rows(lat, (src, dst, n), h0, form, shape, &mirror, |_, w| row((), w)))
    }
}

impl<T: Real, const D: usize, const N: usize, const E: usize> GradRows<T, D, N, E> {
    /// The weights of [`crate::operator::GradientOp::build`] (the same calls, target by target),
    /// stored as row classes.
    ///
    /// # Errors
    ///
    /// As [`crate::operator::GradientOp::build`], the entries counted as class entries.
    pub fn build(&mut self, lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Gradient) -> Result<()> {
        self.build_mirrored(lat, src, dst, h0, form, KernelShape::Radial, |_| 0)
    }

    /// [`crate::operator::GradientOp::build_mirrored`]'s weights (kernel `shape`, target `i` on
    /// the symmetry planes `mirror(i)`), stored as row classes.
    ///
    /// # Errors
    ///
    /// As [`GradRows::build`].
    #[allow(clippy::too_many_arguments)]
    pub fn build_mirrored(&mut self, lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Gradient, shape: KernelShape, mirror: impl Fn(usize) -> u8) -> Result<()> {
        self.store(lat.len(dst), |n, row| gradient_rows(lat, (src, dst, n), h0, form, shape, &mirror, |_, own, w| row(own, w)))
    }

    /// The neighbour pairs and the capacity `E` [`Rows::build`] needs for these arguments,
    /// without storing anything (the same weights are computed, so this costs as much as the
    /// build).
    ///
    /// # Errors
    ///
    /// As [`crate::operator::GradientOp::entries_for`].
    pub fn counts_for(lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Gradient) -> Result<(usize, usize)> {
        Self::counts_for_mirrored(lat, src, dst, h0, form, KernelShape::Radial, |_| 0)
    }

    /// [`GradRows::counts_for`] of [`GradRows::build_mirrored`].
    ///
    /// # Errors
    ///
    /// As [`GradRows::counts_for`].
    pub fn counts_for_mirrored(lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Gradient, shape: KernelShape, mirror: impl Fn(usize) -> u8) -> Result<(usize, usize)> {
        Self::count(lat.len(dst), |n, row| gradient_rows(lat, (src, dst, n), h0, form, shape, &mirror, |_, own, w| row(own, w)))
    }
}

/// Counts the classes [`Rows`] forms from a sequence of rows (each compared with the previous
/// one): their entries and their number.
struct Count<W, O> {
    /// The rows (offsets from their first neighbour) of the two previous targets.
    prev: [heapless::Vec<(u32, W), MAX_LOCAL>; 2],
    prev_own: [Option<O>; 2],
    entries: usize,
    classes: usize,
    pairs: usize,
}

impl<W: Same, O: Same> Count<W, O> {
    fn new() -> Self {
        Count { prev: [heapless::Vec::new(), heapless::Vec::new()], prev_own: [None, None], entries: 0, classes: 0, pairs: 0 }
    }

    /// Takes the next target's row (absolute neighbour indices) and own weight.
    fn row(&mut self, row: &[(u32, W)], own: O) {
        self.pairs += row.len();
        let base = row.first().map_or(0, |r| r.0);
        let equal = |prev: &heapless::Vec<(u32, W), MAX_LOCAL>, po: &Option<O>| {
            po.is_some_and(|o| o.same(&own))
                && prev.len() == row.len()
                && prev.iter().zip(row.iter()).all(|(a, b)| a.0 == b.0.wrapping_sub(base) && a.1.same(&b.1))
        };
        if !(equal(&self.prev[0], &self.prev_own[0]) || equal(&self.prev[1], &self.prev_own[1])) {
            self.entries += row.len();
            self.classes += 1;
        }
        // This row becomes the previous one.
        self.prev.swap(0, 1);
        self.prev_own.swap(0, 1);
        let p = &mut self.prev[0];
        p.clear();
        for &(j, w) in row {
            // Cannot fail: `row` holds at most MAX_LOCAL entries too.
            let _ = p.push((j.wrapping_sub(base), w));
        }
        self.prev_own[0] = Some(own);
    }

    /// The capacity `E` the classes need.
    fn needed(&self) -> usize {
        self.entries.max(self.classes)
    }
}

