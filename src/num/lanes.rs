//! Several target particles at once: a value per lane, with element-wise arithmetic that the
//! compiler turns into vector instructions (SSE2 in the portable x86-64 build, AVX with
//! `-C target-cpu`), and the arithmetic the step shares between its scalar and lane paths.
//!
//! Every lane computes exactly the operations the scalar path computes for its target, in the
//! same order (the step's formulas are written once, generic over [`Arith`], and used by both
//! paths), and IEEE arithmetic is element-wise: the lane path gives the scalar path's bits.

use crate::boundary::stress_index;
use crate::material::{von_mises_square_of, Material, Model, Moduli};
use crate::state::{stress_count, Fields, Sources, Unknowns};
use crate::Real;
use core::ops::{Add, AddAssign, Div, Mul, Sub};

/// Targets per lane group: 4 where AVX makes a lane of four `f64` one register, else 2 (one SSE2
/// register; wider groups spill). Measured with callgrind on the specimen (`bench --quick --only
/// specimen_2d --method tsph`): portable build 99.4 M instructions with 2 lanes, 109.3 M with 4,
/// 114.3 M with 8, 118.0 M without lane groups; AVX2 build 81.4 M with 4, 88.5 M with 2, 101.1 M
/// without.
#[cfg(target_feature = "avx")]
pub const LANES: usize = 4;
/// Targets per lane group (see the AVX variant).
#[cfg(not(target_feature = "avx"))]
pub const LANES: usize = 2;

/// What the shared formulas need of a number: `+`, `-`, `*`, `/`, `+=` and constants from the
/// scalar type. Implemented by the scalar itself and by [`Lane`].
pub trait Arith<T>: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + AddAssign {
    /// The scalar `x` in every lane.
    fn splat(x: T) -> Self;
    /// Zero where a value is below zero, the value elsewhere (a NaN stays NaN).
    fn non_negative(self) -> Self;
}

impl<T: Real> Arith<T> for T {
    #[inline(always)]
    fn splat(x: T) -> Self {
        x
    }
    #[inline(always)]
    fn non_negative(self) -> Self {
        if self < T::ZERO {
            T::ZERO
        } else {
            self
        }
    }
}

/// One value per target of a lane group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lane<T>(pub [T; LANES]);

impl<T: Real> Lane<T> {
    /// The scalar `x` in every lane.
    #[inline(always)]
    pub fn splat(x: T) -> Self {
        Lane([x; LANES])
    }
}

impl<T: Real> Add for Lane<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let mut r = self.0;
        for (a, b) in r.iter_mut().zip(o.0.iter()) {
            *a += *b;
        }
        Lane(r)
    }
}

impl<T: Real> Mul for Lane<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mut r = self.0;
        for (a, b) in r.iter_mut().zip(o.0.iter()) {
            *a *= *b;
        }
        Lane(r)
    }
}

impl<T: Real> Sub for Lane<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let mut r = self.0;
        for (a, b) in r.iter_mut().zip(o.0.iter()) {
            *a -= *b;
        }
        Lane(r)
    }
}

impl<T: Real> Div for Lane<T> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let mut r = self.0;
        for (a, b) in r.iter_mut().zip(o.0.iter()) {
            *a /= *b;
        }
        Lane(r)
    }
}

impl<T: Real> AddAssign for Lane<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        for (a, b) in self.0.iter_mut().zip(o.0.iter()) {
            *a += *b;
        }
    }
}

impl<T: Real> Arith<T> for Lane<T> {
    #[inline(always)]
    fn splat(x: T) -> Self {
        Lane([x; LANES])
    }
    #[inline(always)]
    fn non_negative(self) -> Self {
        let mut r = self.0;
        for a in r.iter_mut() {
            *a = a.non_negative();
        }
        Lane(r)
    }
}

/// Elastic stress rate `D^e : sym(grad v)` (isotropic; plane strain in 2D, uniaxial `E dv/dx` in
/// 1D) from the velocity gradient `l[a][b] = d v_a / d x_b`, in the layout `xx, yy, zz, xy, yz,
/// zx`.
#[inline(always)]
pub fn elastic_rate<T: Real, V: Arith<T>, const D: usize>(young: T, m: &Moduli<T>, l: &[[V; D]; D]) -> [V; 6] {
    let zero = V::splat(T::ZERO);
    let mut r = [zero; 6];
    if D == 1 {
        r[0] = V::splat(young) * l[0][0];
        return r;
    }
    let mut e = [[zero; 3]; 3];
    for a in 0..D {
        for b in 0..D {
            e[a][b] = V::splat(T::of(0.5)) * (l[a][b] + l[b][a]);
        }
    }
    let tr = e[0][0] + e[1][1] + e[2][2];
    let lam = V::splat(m.lam);
    let two_g = V::splat(T::of(2.0) * m.g);
    r[0] = lam * tr + two_g * e[0][0];
    r[1] = lam * tr + two_g * e[1][1];
    r[2] = lam * tr + two_g * e[2][2];
    r[3] = two_g * e[0][1];
    if D == 3 {
        r[4] = two_g * e[1][2];
        r[5] = two_g * e[2][0];
    }
    r
}

/// `u += w * o` on the components dimension `D` uses (the others stay as they are): the
/// operation of [`Fields::add_scaled_in`], for any [`Arith`].
#[inline(always)]
pub fn add_scaled<T: Real, V: Arith<T>, const D: usize>(u: &mut Fields<V>, w: V, o: &Fields<V>) {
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
pub fn zero<T: Real, V: Arith<T>>() -> Fields<V> {
    let z = V::splat(T::ZERO);
    Fields { s: [z; 6], v: [z; 3], evp: z }
}

/// Rates `dU/dt` from the velocity gradient `gv`, the stress gradients `gs` (only the in-plane
/// components are read) and the viscoplastic source (`src_s`, `src_evp`): `d sigma/dt =
/// D^e : sym(grad v) + S`, `d v_a/dt = (sum_b d sigma_ab / d x_b) / rho`, `d evp/dt = gamma <phi>`.
///
/// `src_evp` is an interpolation of the neighbours' `gamma <phi>`, each non-negative; near a
/// boundary the corrected weights extrapolate (some are negative) and the sum can fall below zero.
/// The rate of `evp` is then taken as zero: an equivalent plastic strain never decreases (eq. 6:
/// `evp` is the time integral of `gamma <phi> >= 0`). Departs from the printed scheme, which
/// interpolates `evp`'s source like the others; inside the body the weights are positive and
/// nothing changes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn rates<T: Real, V: Arith<T>, const D: usize>(
    young: T,
    m: &Moduli<T>,
    inv_rho: T,
    gv: &[[V; D]; D],
    gs: &[[V; D]; 6],
    src_s: &[V; 6],
    src_evp: V,
) -> Fields<V> {
    let mut r = zero::<T, V>();
    let el = elastic_rate::<T, V, D>(young, m, gv);
    for c in 0..6 {
        r.s[c] = el[c] + src_s[c];
    }
    for a in 0..D {
        let mut div = V::splat(T::ZERO);
        for b in 0..D {
            div += gs[stress_index(a, b)][b];
        }
        r.v[a] = div * V::splat(inv_rho);
    }
    r.evp = src_evp.non_negative();
    r
}

/// The fields of `LANES` consecutive particles, one lane each (the components dimension `D`
/// uses; the others zero).
#[inline(always)]
pub fn load<T: Real, F: Unknowns<T>, const D: usize>(f: &[F; LANES]) -> Fields<Lane<T>> {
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
pub fn load_sources<T: Real, S: Sources<T>, const D: usize>(s: &[S; LANES]) -> ([Lane<T>; 6], Lane<T>) {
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
pub fn lane<T: Real, const D: usize>(u: &Fields<Lane<T>>, l: usize) -> Fields<T> {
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
pub fn all_finite<T: Real, const D: usize>(u: &Fields<Lane<T>>) -> bool {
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

/// True when, for every lane of `u`, [`Material::source_with`] in dimension `D` returns the zero
/// source by its first tests, without an error: the elastic model; or `F0 > 0` and, in 1D,
/// `!(|sigma| > F0)`, in 2D and 3D `3 J2 <= F0^2 (1 - 4 eps)` with `F0^2` normal and finite. The
/// same operations as there, one lane per particle, so "true" is exactly what the scalar path
/// decides; "false" says nothing (each lane's source is then evaluated as before).
#[inline(always)]
pub fn surely_elastic<T: Real, const D: usize>(mat: &Material<T>, u: &Fields<Lane<T>>) -> bool {
    let Model::Perzyna(p) = &mat.model else {
        return true;
    };
    // F0 per lane: `r_max` element-wise (the larger, the first when not smaller).
    let y = Lane::splat(p.yield_stress) + Lane::splat(p.hardening) * u.evp;
    let r = p.residual_yield;
    let f0 = Lane(y.0.map(|x| if r > x { r } else { x }));
    // No short-circuit: the tests of all lanes are formed side by side (`&`, not `&&`).
    let mut ok = true;
    if D == 1 {
        for l in 0..LANES {
            ok &= (f0.0[l] > T::ZERO) & !(u.s[0].0[l].r_abs() > f0.0[l]);
        }
        return ok;
    }
    let q = von_mises_square_of::<T, Lane<T>>(&u.s);
    let f0s = f0 * f0;
    let bound = f0s * Lane::splat(T::ONE - T::of(4.0) * T::EPS);
    for l in 0..LANES {
        ok &= (f0.0[l] > T::ZERO) & (f0s.0[l] >= T::MIN_NORMAL) & f0s.0[l].r_finite() & (q.0[l] <= bound.0[l]);
    }
    ok
}
