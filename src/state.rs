//! The unknowns carried by each particle.

use crate::error::{Error, Result};
use crate::num::arith::Arith;
use crate::num::lanes::{Lane, LANES};
use crate::Real;

/// Unknowns of one particle: the vector `U` of eq. 14 plus the equivalent viscoplastic strain.
///
/// Stress layout `xx, yy, zz, xy, yz, zx` \[Pa\], tension positive; velocity \[m/s\]; unused
/// components (for instance all but `s[0]`, `v[0]` in 1D) stay zero.
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub struct Fields<T> {
    /// Cauchy stress \[Pa\], tension positive.
    pub s: [T; 6],
    /// Velocity \[m/s\].
    pub v: [T; 3],
    /// Equivalent viscoplastic strain `evp` \[-\] (eq. 6).
    pub evp: T,
}

impl<T: Real> Fields<T> {
    /// All zero.
    pub const ZERO: Self = Fields {
        s: [T::ZERO; 6],
        v: [T::ZERO; 3],
        evp: T::ZERO,
    };

    /// `self += w * o` on the components dimension `D` uses (the others are zero in both).
    #[inline(always)]
    pub fn add_scaled_in<const D: usize>(&mut self, w: T, o: &Self) {
        add_scaled::<T, T, D>(self, w, o)
    }

    /// `self += w * o`, component-wise.
    #[inline(always)]
    pub fn add_scaled(&mut self, w: T, o: &Self) {
        for c in 0..6 {
            self.s[c] += w * o.s[c];
        }
        for c in 0..3 {
            self.v[c] += w * o.v[c];
        }
        self.evp += w * o.evp;
    }
}

/// Number of stress components tracked in dimension `d`: 1 (uniaxial bar), 4 (plane strain:
/// `xx, yy, zz, xy`), 6.
pub const fn stress_count(d: usize) -> usize {
    match d {
        1 => 1,
        2 => 4,
        _ => 6,
    }
}

/// Index in the stress layout of the component `sigma_ab`.
pub const fn stress_index(a: usize, b: usize) -> usize {
    match (a, b) {
        (0, 0) => 0,
        (1, 1) => 1,
        (2, 2) => 2,
        (0, 1) | (1, 0) => 3,
        (1, 2) | (2, 1) => 4,
        _ => 5,
    }
}

/// Read access to one particle's unknowns, component by component: what the step's operators
/// read of a particle set ([`Packed`], the workspace's storage of both sets). Components beyond
/// what the storage holds read as zero (they are zero in a [`Fields`] of that dimension too).
pub(crate) trait Unknowns<T: Real>: Copy {
    /// All zero.
    const ZERO: Self;
    /// Stress component `c` (layout of [`Fields::s`]).
    fn stress_at(&self, c: usize) -> T;
    /// Velocity component `c`.
    fn vel_at(&self, c: usize) -> T;
    /// The equivalent viscoplastic strain.
    fn evp_of(&self) -> T;
}

/// Copies the leading elements `dst` and `src` have in common (packing and unpacking).
#[inline(always)]
fn copy_common<T: Copy>(dst: &mut [T], src: &[T]) {
    for (d, x) in dst.iter_mut().zip(src.iter()) {
        *d = *x;
    }
}

/// One particle's unknowns as the workspace stores them in dimension `D`: the first `2 D`
/// stress components of [`Fields::s`] in its order (1D: `xx` and an unused `yy`; 2D: `xx, yy,
/// zz, xy`; 3D: all six), the `D` velocities and `evp`: 4, 7 and 10 numbers in 1D, 2D and 3D
/// where [`Fields`] always holds 10. Packing and unpacking copy the numbers (the components the
/// dimension does not use are zero in a [`Fields`] of the step, and stay zero), so a step on
/// packed values computes the same bits.
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Zeroable)]
pub(crate) struct Packed<T, const D: usize> {
    s: [[T; D]; 2],
    v: [T; D],
    evp: T,
}

impl<T: Real, const D: usize> Packed<T, D> {
    /// All zero.
    pub(crate) const ZERO: Self = Packed {
        s: [[T::ZERO; D]; 2],
        v: [T::ZERO; D],
        evp: T::ZERO,
    };

    /// The components of `f` that dimension `D` stores.
    #[inline(always)]
    pub(crate) fn pack(f: &Fields<T>) -> Self {
        let mut p = Self::ZERO;
        copy_common(p.s.as_flattened_mut(), &f.s);
        copy_common(&mut p.v, &f.v);
        p.evp = f.evp;
        p
    }

    /// As [`Fields`], the components not stored zero.
    #[inline(always)]
    pub(crate) fn unpack(&self) -> Fields<T> {
        let mut f = Fields::ZERO;
        copy_common(&mut f.s, self.s.as_flattened());
        copy_common(&mut f.v, &self.v);
        f.evp = self.evp;
        f
    }
}

impl<T: Real, const D: usize> Unknowns<T> for Packed<T, D> {
    const ZERO: Self = Packed::<T, D>::ZERO;
    #[inline(always)]
    fn stress_at(&self, c: usize) -> T {
        self.s.as_flattened().get(c).copied().unwrap_or(T::ZERO)
    }
    #[inline(always)]
    fn vel_at(&self, c: usize) -> T {
        self.v.get(c).copied().unwrap_or(T::ZERO)
    }
    #[inline(always)]
    fn evp_of(&self) -> T {
        self.evp
    }
}

/// Read access to one particle's viscoplastic source, like [`Unknowns`].
pub(crate) trait Sources<T: Real>: Copy {
    /// All zero.
    const ZERO: Self;
    /// Stress-rate component `c` (layout of [`Fields::s`]).
    fn src_stress_at(&self, c: usize) -> T;
    /// The rate of `evp`.
    fn src_evp(&self) -> T;
}

/// One particle's source as the workspace stores it in dimension `D` (the first `2 D` stress
/// rates and the rate of `evp`: 3, 5 and 7 numbers where [`Source`] holds 7),
/// like [`Packed`].
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Zeroable)]
pub(crate) struct PackedSource<T, const D: usize> {
    stress: [[T; D]; 2],
    evp: T,
}

impl<T: Real, const D: usize> PackedSource<T, D> {
    /// All zero.
    pub(crate) const ZERO: Self = PackedSource {
        stress: [[T::ZERO; D]; 2],
        evp: T::ZERO,
    };

    /// The components of `s` that dimension `D` stores.
    #[inline(always)]
    pub(crate) fn pack(s: &Source<T>) -> Self {
        let mut p = Self::ZERO;
        copy_common(p.stress.as_flattened_mut(), &s.stress);
        p.evp = s.evp;
        p
    }

    /// 1 when every component is zero (`+0` or `-0`), else 0 (`Workspace::real_quiet`).
    #[inline(always)]
    pub(crate) fn quiet(&self) -> u8 {
        u8::from(self.stress.as_flattened().iter().all(|x| *x == T::ZERO) && self.evp == T::ZERO)
    }
}

impl<T: Real, const D: usize> Sources<T> for PackedSource<T, D> {
    const ZERO: Self = PackedSource::<T, D>::ZERO;
    #[inline(always)]
    fn src_stress_at(&self, c: usize) -> T {
        self.stress.as_flattened().get(c).copied().unwrap_or(T::ZERO)
    }
    #[inline(always)]
    fn src_evp(&self) -> T {
        self.evp
    }
}

/// A read-only view of a particle set's unknowns, one [`Fields`] per particle ([`crate::Solver::real`]).
///
/// The workspace stores each particle in the components its dimension uses (2D: four stresses,
/// two velocities and `evp`, 56 bytes in `f64` where a [`Fields`] takes 80); the view hands out
/// [`Fields`] by value, with the components the dimension does not use zero, as a `&[Fields]`
/// would.
///
/// ```
/// use tsph::{cases, Kernel, Material, Model, Solver, Workspace};
///
/// let m = Material::<f64> { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic };
/// let bar = cases::bar(1.0, 11, m, 1.0, 2.5e-3, 5e-5, Kernel::default())?;
/// let mut ws = Workspace::<f64, 1, 11, 6>::new();
/// let mut solver = Solver::new(bar, &mut ws)?;
/// solver.step()?;
/// let real = solver.real();
/// assert_eq!(real.len(), 11);
/// // The pushed end (x = 0) moves with the prescribed velocity, the fixed one (x = 1 m) does not;
/// // the components the bar does not use are zero.
/// assert_eq!(real.get(0).map(|f| f.v[0]), Some(1.0));
/// assert_eq!(real.last().map(|f| f.v[0]), Some(0.0));
/// assert!(real.iter().all(|f| f.s[1..].iter().all(|x| *x == 0.0) && f.v[1..] == [0.0, 0.0]));
/// assert_eq!(real.get(11), None);
/// # Ok::<(), tsph::Error>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Particles<'a, T, const D: usize> {
    packed: &'a [Packed<T, D>],
}

impl<'a, T: Real, const D: usize> Particles<'a, T, D> {
    /// The view of stored particles.
    pub(crate) fn of(packed: &'a [Packed<T, D>]) -> Self {
        Particles { packed }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.packed.len()
    }

    /// True when there is no particle.
    pub fn is_empty(&self) -> bool {
        self.packed.is_empty()
    }

    /// The unknowns of particle `i`, or `None` past the end.
    pub fn get(&self, i: usize) -> Option<Fields<T>> {
        self.packed.get(i).map(Packed::unpack)
    }

    /// The unknowns of the last particle.
    pub fn last(&self) -> Option<Fields<T>> {
        self.packed.last().map(Packed::unpack)
    }

    /// The particles in index order.
    pub fn iter(&self) -> ParticlesIter<'a, T, D> {
        ParticlesIter { inner: self.packed.iter() }
    }

}

impl<'a, T: Real, const D: usize> IntoIterator for Particles<'a, T, D> {
    type Item = Fields<T>;
    type IntoIter = ParticlesIter<'a, T, D>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// The iterator of [`Particles::iter`]: each particle's [`Fields`], by value.
#[derive(Debug, Clone)]
pub struct ParticlesIter<'a, T, const D: usize> {
    inner: core::slice::Iter<'a, Packed<T, D>>,
}

impl<T: Real, const D: usize> Iterator for ParticlesIter<'_, T, D> {
    type Item = Fields<T>;
    #[inline]
    fn next(&mut self) -> Option<Fields<T>> {
        self.inner.next().map(Packed::unpack)
    }
    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        self.inner.size_hint()
    }
}

impl<T: Real, const D: usize> DoubleEndedIterator for ParticlesIter<'_, T, D> {
    #[inline]
    fn next_back(&mut self) -> Option<Fields<T>> {
        self.inner.next_back().map(Packed::unpack)
    }
}

impl<T: Real, const D: usize> ExactSizeIterator for ParticlesIter<'_, T, D> {}

/// Viscoplastic source at one particle: stress rate (layout of the module docs) and `d evp/dt`.
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub struct Source<T> {
    /// `-D^e d eps_vp/dt` \[Pa/s\].
    pub stress: [T; 6],
    /// `d evp/dt = gamma <phi>` \[1/s\].
    pub evp: T,
}

/// The number of step `step + 1`, or an error once the counter is at `u64::MAX` (a restored
/// state can put it there): no overflow, in debug or release.
pub(crate) fn next_step(step: u64) -> Result<u64> {
    step.checked_add(1).ok_or(Error::Invalid {
        what: "step counter at its largest value (u64::MAX): no further step can be numbered",
    })
}

// The fields of a lane group: one particle per lane.

/// `u += w * o` on the components dimension `D` uses (the others stay as they are): the
/// operation of [`Fields::add_scaled_in`], for any [`Arith`].
#[inline(always)]
pub(crate) fn add_scaled<T: Real, V: Arith<T>, const D: usize>(u: &mut Fields<V>, w: V, o: &Fields<V>) {
    for c in 0..stress_count(D) {
        u.s[c] += w * o.s[c];
    }
    for c in 0..D {
        u.v[c] += w * o.v[c];
    }
    u.evp += w * o.evp;
}

/// `u += w * o` on the components dimension `D` uses, `o` read through [`Unknowns`]: the
/// operations of [`add_scaled`] in its order, for a particle of any storage.
#[inline(always)]
pub(crate) fn add_scaled_from<T: Real, F: Unknowns<T>, const D: usize>(u: &mut Fields<T>, w: T, o: &F) {
    for c in 0..stress_count(D) {
        u.s[c] += w * o.stress_at(c);
    }
    for c in 0..D {
        u.v[c] += w * o.vel_at(c);
    }
    u.evp += w * o.evp_of();
}

/// All zero.
#[inline(always)]
pub(crate) fn zero<T: Real, V: Arith<T>>() -> Fields<V> {
    let z = V::splat(T::ZERO);
    Fields { s: [z; 6], v: [z; 3], evp: z }
}

/// The fields of `LANES` consecutive particles, one lane each (the components dimension `D`
/// uses; the others zero).
#[inline(always)]
pub(crate) fn load<T: Real, F: Unknowns<T>, const D: usize>(f: &[F; LANES]) -> Fields<Lane<T>> {
    let mut u = zero::<T, Lane<T>>();
    for l in 0..LANES {
        for c in 0..stress_count(D) {
            u.s[c].0[l] = f[l].stress_at(c);
        }
        for c in 0..D {
            u.v[c].0[l] = f[l].vel_at(c);
        }
        u.evp.0[l] = f[l].evp_of();
    }
    u
}

/// The sources of `LANES` consecutive particles, one lane each (`stress_count(D)` components).
#[inline(always)]
pub(crate) fn load_sources<T: Real, S: Sources<T>, const D: usize>(s: &[S; LANES]) -> ([Lane<T>; 6], Lane<T>) {
    let z = Lane::splat(T::ZERO);
    let (mut st, mut e) = ([z; 6], z);
    for l in 0..LANES {
        for c in 0..stress_count(D) {
            st[c].0[l] = s[l].src_stress_at(c);
        }
        e.0[l] = s[l].src_evp();
    }
    (st, e)
}

/// Lane `l` of `u` as one particle's fields (components beyond dimension `D` zero).
#[inline(always)]
pub(crate) fn lane<T: Real, const D: usize>(u: &Fields<Lane<T>>, l: usize) -> Fields<T> {
    let mut f = Fields::ZERO;
    let l = l % LANES;
    for c in 0..stress_count(D) {
        f.s[c] = u.s[c].0[l];
    }
    for c in 0..D {
        f.v[c] = u.v[c].0[l];
    }
    f.evp = u.evp.0[l];
    f
}

/// True when every lane of `u` is finite in the components dimension `D` uses (the others are
/// zero in a lane group): then the finiteness check of each lane's particle passes. `x * 0` is
/// a zero for a finite `x` and NaN for an infinite or NaN one, and a sum of zeros is a zero, so
/// one sum per lane replaces a test per component (the scalar check still runs, and names the
/// field, when this says `false`).
#[inline(always)]
pub(crate) fn all_finite<T: Real, const D: usize>(u: &Fields<Lane<T>>) -> bool {
    let z = Lane::splat(T::ZERO);
    let mut acc = z;
    for c in 0..stress_count(D) {
        acc += u.s[c] * z;
    }
    for c in 0..D {
        acc += u.v[c] * z;
    }
    acc += u.evp * z;
    acc.0.iter().fold(true, |ok, &x| ok & (x == T::ZERO))
}
