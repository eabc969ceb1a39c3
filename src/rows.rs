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
//! A new row is compared with the class of the previous target and with the [`RECENT`] most
//! recent classes, bit for bit (`0.0` and `-0.0` differ); a row equal to an older class gets a new
//! class (correct, only less compact). Two consecutive targets are "shifted copies" (the lane
//! groups of [`crate::lanes`]) exactly when they share a class and their bases differ by one.

use crate::error::{Error, Result, Set};
use crate::lattice::Lattice;
use crate::operator::{fits, gradient_weights, interpolation_weights, At, Gradient, Interpolation, ENTRIES, MAX_LOCAL};
use crate::Real;

/// How many of the most recent classes a new row is compared with (besides the previous target's
/// class).
pub const RECENT: usize = 8;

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
    /// Neighbour indices with their weights, in stored order.
    #[inline(always)]
    pub fn pairs(&self) -> impl Iterator<Item = (usize, W)> + '_ {
        let b = self.base;
        self.offsets.iter().zip(self.weights.iter()).map(move |(&o, &w)| (b.wrapping_add(o) as usize, w))
    }
}

/// An operator as row classes: `N` targets (and at most `N` classes), `E` class entries.
///
/// Size: `12 N + (N + 1) size_of::<O>() + (4 + size_of::<W>()) E` bytes plus six words, rounded
/// up to a multiple of 8.
#[derive(Debug, Clone, bytemuck::Zeroable)]
pub struct Rows<W: Copy, O: Copy, const N: usize, const E: usize> {
    targets: usize,
    classes: usize,
    /// Class entries stored.
    entries: usize,
    /// Entries of the row being filled (stored after `entries` while they fit).
    pending: usize,
    /// Neighbour pairs of all targets.
    pairs: usize,
    /// Class entries a workspace needs: the most `entries + pending` reached (or, once something
    /// did not fit, an upper bound).
    needed: usize,
    /// The zero own weight (of an out-of-range row).
    zero: O,
    class: [u32; N],
    base: [u32; N],
    /// Per class, the end of its entries.
    end: [u32; N],
    /// Per class, its own weight.
    own: [O; N],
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
            needed: 0,
            zero: zo,
            class: [0; N],
            base: [0; N],
            end: [0; N],
            own: [zo; N],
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
        self.needed = 0;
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

    /// The entry capacity `E` this operator's build needs (stored entries plus the room of the
    /// row being compared, at its largest).
    pub fn needed(&self) -> usize {
        self.needed
    }

    /// Appends neighbour `j` with weight `w` to the current row.
    ///
    /// # Errors
    ///
    /// None: an entry that does not fit is counted, and [`Rows::finish`] reports the capacity
    /// error with the number of entries needed.
    pub fn push_entry(&mut self, j: usize, w: W) -> Result<()> {
        let e = self.entries + self.pending;
        if let (Some(ix), Some(wx)) = (self.offset.get_mut(e), self.weight.get_mut(e)) {
            *ix = j as u32;
            *wx = w;
        }
        self.pending += 1;
        Ok(())
    }

    /// Closes the current row with own weight `own`: it joins the previous target's class or a
    /// recent one if equal to the bit, else becomes a new class.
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
        let (a, n) = (self.entries, self.pending);
        self.pending = 0;
        self.pairs += n;
        let stored = a + n <= E;
        self.needed = self.needed.max(a + n);
        let mut base = 0u32;
        if stored {
            // Absolute indices to offsets from the first neighbour.
            base = self.offset.get(a).copied().unwrap_or(0);
            if let Some(offs) = self.offset.get_mut(a..a + n) {
                for o in offs.iter_mut() {
                    *o = o.wrapping_sub(base);
                }
            }
        }
        let mut found = None;
        if stored {
            let prev = t.checked_sub(1).and_then(|p| self.class.get(p)).map(|&c| c as usize);
            let recent = self.classes.saturating_sub(RECENT)..self.classes;
            for c in prev.into_iter().chain(recent.rev()) {
                if c < self.classes && self.equal(c, a, n, &own) {
                    found = Some(c);
                    break;
                }
            }
        }
        let c = match found {
            Some(c) => c,
            None => {
                // A new class (or, not stored, a placeholder: `finish` fails the build).
                let c = self.classes;
                if let (Some(e), Some(o)) = (self.end.get_mut(c), self.own.get_mut(c)) {
                    *e = (a + n).min(E) as u32;
                    *o = own;
                }
                self.classes = c + 1;
                self.entries = a + n;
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

    /// True when class `c` equals the `n` entries at `a` with own weight `own`.
    fn equal(&self, c: usize, a: usize, n: usize, own: &O) -> bool {
        let (s, e) = self.span(c);
        if e - s != n || !self.own.get(c).is_some_and(|o| o.same(own)) {
            return false;
        }
        match (self.offset.get(s..e), self.offset.get(a..a + n), self.weight.get(s..e), self.weight.get(a..a + n)) {
            (Some(o1), Some(o2), Some(w1), Some(w2)) => o1 == o2 && w1.iter().zip(w2.iter()).all(|(x, y)| x.same(y)),
            _ => false,
        }
    }

    /// Entries of class `c`.
    #[inline(always)]
    fn span(&self, c: usize) -> (usize, usize) {
        let a = if c == 0 { 0 } else { self.end.get(c - 1).copied().unwrap_or(0) as usize };
        let b = self.end.get(c).copied().unwrap_or(0) as usize;
        (a, b.max(a))
    }

    /// `Ok` if the neighbour pairs fit the capacity `E`, else the capacity error with their
    /// number. `E` keeps the meaning it has for [`crate::operator::Stencil`] (and in
    /// [`crate::Requirements`]): the operator's neighbour pairs. The classes never need more
    /// ([`Rows::needed`] is at most the pairs), usually far fewer.
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] (operator entries) when the operator has more than `E` pairs.
    pub fn finish(&self) -> Result<()> {
        fits::<E>(ENTRIES, self.pairs.max(self.needed))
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

/// `n` if `n` targets fit the capacity `N`.
fn targets<const N: usize>(n: usize) -> Result<usize> {
    if n > N {
        return Err(Error::Capacity {
            what: "particles (operator targets)",
            needed: n,
            capacity: N,
        });
    }
    Ok(n)
}

/// Attaches the target particle to an `IllConditioned` error.
fn at(e: Error, set: Set, particle: usize) -> Error {
    match e {
        Error::IllConditioned { .. } => Error::IllConditioned { set, particle },
        other => other,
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
        self.build_mirrored(lat, src, dst, h0, form, |_| 0)
    }

    /// [`crate::operator::InterpolationOp::build_mirrored`]'s weights (target `i` on the
    /// symmetry planes `mirror(i)`), stored as row classes.
    ///
    /// # Errors
    ///
    /// As [`InterpRows::build`].
    pub fn build_mirrored<const D: usize>(
        &mut self,
        lat: &Lattice<T, D>,
        src: Set,
        dst: Set,
        h0: T,
        form: Interpolation,
        mirror: impl Fn(usize) -> u8,
    ) -> Result<()> {
        let n = targets::<N>(lat.len(dst))?;
        self.reset();
        let mut w = heapless::Vec::<(u32, T), MAX_LOCAL>::new();
        for i in 0..n {
            let p = At::particle(lat, dst, i).mirrored(mirror(i));
            interpolation_weights(lat, src, &p, h0, form, &mut w).map_err(|e| at(e, dst, i))?;
            for &(j, wj) in w.iter() {
                self.push_entry(j as usize, wj)?;
            }
            self.end_row(())?;
        }
        self.finish()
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
        self.build_mirrored(lat, src, dst, h0, form, |_| 0)
    }

    /// [`crate::operator::GradientOp::build_mirrored`]'s weights (target `i` on the symmetry
    /// planes `mirror(i)`), stored as row classes.
    ///
    /// # Errors
    ///
    /// As [`GradRows::build`].
    pub fn build_mirrored(
        &mut self,
        lat: &Lattice<T, D>,
        src: Set,
        dst: Set,
        h0: T,
        form: Gradient,
        mirror: impl Fn(usize) -> u8,
    ) -> Result<()> {
        let n = targets::<N>(lat.len(dst))?;
        self.reset();
        let mut w = heapless::Vec::<(u32, [T; D]), MAX_LOCAL>::new();
        for i in 0..n {
            let p = At::particle(lat, dst, i).mirrored(mirror(i));
            let own = gradient_weights(lat, src, &p, h0, form, &mut w).map_err(|e| at(e, dst, i))?;
            for &(j, g) in w.iter() {
                self.push_entry(j as usize, g)?;
            }
            self.end_row(own)?;
        }
        self.finish()
    }
}
