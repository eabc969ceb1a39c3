//! Corrected SPH operators precomputed as weights: interpolation (eq. 28) and gradient (eq. 29-30).
//!
//! With a Lagrangian kernel (section 3.2.1) neighbours and weights never change, so each operator
//! is built once, as a compressed row list: for every target particle, its source neighbours and
//! one weight each. A step is then a sparse gather over fixed weights.
//!
//! Two departures from the printed equations, both measured (docs/method.md and docs/validation.md) and both
//! selectable so the printed forms can still be run:
//!
//! * **Gradient, difference form.** Printed eq. 29 is `grad f_i = C_i sum_j f_j grad W_ij V_j`; it
//!   reproduces linear fields only where `sum_j grad W_ij V_j = 0`, i.e. not at boundary particles.
//!   The paper defines `f_ij = f_i - f_j` right after eq. 29; the form used by default,
//!   `grad f_i = C_i sum_j (f_j - f_i) grad W_ij V_j` with `C_i` of eq. 30, is exact for linear
//!   fields at every particle. It is stored as the neighbour weights `g_ij = C_i grad W_ij V_j`
//!   plus one "own" weight `-sum_j g_ij` applied to the target's own value.
//! * **Interpolation, linear correction.** Eq. 28 (Shepard) reproduces constants only; next to a
//!   bar end it weights the two neighbours 1 : 1/2 (the end particle owns half a cell), which gave a
//!   17 % overshoot at the wall. The default adds the linear correction of a reproducing kernel
//!   (linear moving least squares with the same kernel weights `W_ij V_j`), exact for linear fields.
//!   In the interior of a regular lattice the two coincide.
//!
//! **Deficient supports.** The support `2h` is chosen per target: it starts at `2 h0` and grows by
//! a factor 1.25 until the target's correction matrix (eq. 30, or the moment matrix of the linear
//! interpolation) is well conditioned (reciprocal condition number in the 1-norm at least
//! [`RCOND_MIN`]), up to [`MAX_GROWTH`] times `h0`. This handles the 1D end particle (one virtual
//! neighbour cannot fit a line) and the 2D corner particle (one virtual neighbour: `C_i` singular)
//! deliberately, and only where needed. Beyond the limit the build fails with
//! [`Error::IllConditioned`].

use crate::error::{Error, Result, Set};
use crate::operator::kernel::{self, KernelShape};
use crate::domain::lattice::Lattice;
use crate::Real;
use nalgebra::{Matrix3, Matrix4};

/// Smallest accepted reciprocal condition number (1-norm) of a correction matrix.
pub const RCOND_MIN: f64 = 1e-3;
/// Largest smoothing length a deficient particle may grow to, in units of `h0`.
pub const MAX_GROWTH: f64 = 4.0;
/// Growth factor of the smoothing length per attempt.
pub const GROWTH_STEP: f64 = 1.25;
/// Most supports tried per target: `h0 * 1.25^k` for `k = 0..7` (`1.25^6 = 3.81 <= 4 <
/// 1.25^7`). The loops are bounded by this count, not by a float comparison, so that a smoothing
/// length that does not grow (`h0 = 0`, or a denormal that `h * 1.25` rounds back to itself)
/// cannot loop forever.
pub const GROWTH_ATTEMPTS: usize = 7;
/// Most neighbours one target may have while its weights are computed.
pub const MAX_LOCAL: usize = 128;

/// How a real particle on a symmetry face (a [`crate::Boundary::symmetry`] face) completes its
/// one-sided support.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SymmetryPlanes {
    /// [`SymmetryPlanes::Mirror`] with a limited half step ([`crate::Limiter`] other than
    /// `None`), [`SymmetryPlanes::Grow`] with the paper's scheme (whose results it keeps bit
    /// for bit). Default.
    #[default]
    Auto,
    /// The mirror images of the source particles across the plane complete the support
    /// ([`At::mirrored`]): a plane wave along the face stays uniform across it, as the exact
    /// solution does.
    Mirror,
    /// The support grows until the correction matrix is well conditioned, as on every other
    /// face (the paper's construction).
    Grow,
}

/// Which form of eq. 28 to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Eq. 28 as printed: `f_i = sum_j f_j W_ij V_j / sum_j W_ij V_j` (zeroth-order complete).
    Shepard,
    /// Eq. 28 with a linear correction (reproducing kernel): first-order complete. Default.
    Linear,
}

/// Which form of eq. 29 to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gradient {
    /// Eq. 29 as printed: `C_i sum_j f_j grad W_ij V_j`; not first-order complete at boundaries.
    Printed,
    /// `C_i sum_j (f_j - f_i) grad W_ij V_j`: first-order complete everywhere. Default.
    Difference,
}

/// A compressed row list of weights: for target `i`, entries `end[i-1]..end[i]`.
///
/// `W` is the weight type: a scalar for interpolation, a `D`-vector for gradients. Capacities are
/// const generics: `N` targets, `E` entries in all. Size: `4 N + (4 + size_of::<W>()) E` bytes plus
/// two words.
#[derive(Debug, Clone, bytemuck::Zeroable)]
pub struct Stencil<W: Copy, const N: usize, const E: usize> {
    targets: usize,
    entries: usize,
    end: [u32; N],
    index: [u32; E],
    weight: [W; E],
}

impl<W: Copy, const N: usize, const E: usize> Stencil<W, N, E> {
    /// An empty stencil; `zero` fills the weight array.
    pub const fn new(zero: W) -> Self {
        Stencil {
            targets: 0,
            entries: 0,
            end: [0; N],
            index: [0; E],
            weight: [zero; E],
        }
    }

    /// Number of targets.
    pub fn targets(&self) -> usize {
        self.targets
    }

    /// Number of entries (neighbour pairs) in all.
    pub fn entries(&self) -> usize {
        self.entries
    }

    /// Empties the stencil (capacity unchanged).
    pub fn reset(&mut self) {
        self.targets = 0;
        self.entries = 0;
    }

    /// Appends neighbour `j` with weight `w` to the current row.
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] if the stencil already holds `E` entries. (The operator builds report
    /// the exact total needed; this counts one entry at a time.)
    pub fn push_entry(&mut self, j: usize, w: W) -> Result<()> {
        let e = self.entries;
        match (self.index.get_mut(e), self.weight.get_mut(e)) {
            (Some(ix), Some(wx)) => {
                *ix = j as u32;
                *wx = w;
                self.entries = e + 1;
                Ok(())
            }
            _ => Err(Error::Capacity {
                what: ENTRIES,
                needed: e + 1,
                capacity: E,
            }),
        }
    }

    /// Closes the current row: the next entries belong to the next target.
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] if the stencil already holds `N` rows.
    pub fn end_row(&mut self) -> Result<()> {
        let t = self.targets;
        let slot = self.end.get_mut(t).ok_or(Error::Capacity {
            what: "operator targets",
            needed: t + 1,
            capacity: N,
        })?;
        *slot = self.entries as u32;
        self.targets = t + 1;
        Ok(())
    }

    /// Neighbour indices and weights of target `i` (empty if `i` is out of range).
    #[inline]
    pub fn row(&self, i: usize) -> (&[u32], &[W]) {
        let a = if i == 0 {
            0
        } else {
            self.end.get(i - 1).copied().unwrap_or(0) as usize
        };
        let b = self.end.get(i).copied().unwrap_or(0) as usize;
        match (self.index.get(a..b), self.weight.get(a..b)) {
            (Some(ix), Some(w)) => (ix, w),
            _ => (&[], &[]),
        }
    }

    /// True when row `t` is row `t - 1` moved by one source index: the same length, every
    /// neighbour index one higher, and weights equal by `same` (the step then computes the two
    /// targets, and the next ones, as lanes of one vector operation).
    pub fn shifted(&self, t: usize, same: impl Fn(&W, &W) -> bool) -> bool {
        if t == 0 || t >= self.targets {
            return false;
        }
        let (a, wa) = self.row(t - 1);
        let (b, wb) = self.row(t);
        a.len() == b.len()
            && !a.is_empty()
            && a.iter().zip(b.iter()).all(|(x, y)| x.checked_add(1) == Some(*y))
            && wa.iter().zip(wb.iter()).all(|(x, y)| same(x, y))
    }

    /// Largest number of neighbours of one target.
    pub fn max_row(&self) -> usize {
        (0..self.targets)
            .map(|i| self.row(i).0.len())
            .max()
            .unwrap_or(0)
    }
}

/// Fills a stencil while its entries fit and counts every entry pushed, so that a build that
/// overflows can name the exact number of entries it needs (not just "one more").
pub(crate) struct Filler<'a, W: Copy, const N: usize, const E: usize> {
    stencil: &'a mut Stencil<W, N, E>,
    needed: usize,
}

impl<'a, W: Copy, const N: usize, const E: usize> Filler<'a, W, N, E> {
    /// Empties `stencil` and starts counting.
    pub(crate) fn new(stencil: &'a mut Stencil<W, N, E>) -> Self {
        stencil.reset();
        Filler { stencil, needed: 0 }
    }

    /// Appends `(j, w)` to the current row if it fits; counts it either way.
    pub(crate) fn push(&mut self, j: usize, w: W) {
        self.needed += 1;
        if self.needed <= E {
            // Cannot fail: there is room for entry `needed - 1`.
            let _ = self.stencil.push_entry(j, w);
        }
    }

    /// Closes the current row.
    pub(crate) fn end_row(&mut self) -> Result<()> {
        self.stencil.end_row()
    }

    /// `Ok` if every entry fitted, else the capacity error with the exact total.
    pub(crate) fn finish(self) -> Result<()> {
        fits::<E>(ENTRIES, self.needed)
    }
}

/// What [`Error::Capacity`] calls an operator's entries.
pub(crate) const ENTRIES: &str = "operator entries (neighbour pairs)";

/// `Ok` if `needed` entries fit the capacity `E`.
pub(crate) fn fits<const E: usize>(what: &'static str, needed: usize) -> Result<()> {
    if needed > E {
        return Err(Error::Capacity {
            what,
            needed,
            capacity: E,
        });
    }
    Ok(())
}

/// Scratch list of one target's neighbours: index, offset `x_j - x_i`, volume `V_j`, and the
/// mirror image it stands for (0: the particle itself; bit `k`: reflected across the target's
/// symmetry plane normal to axis `k`).
type Local<T, const D: usize> = heapless::Vec<(u32, [T; D], T, u8), MAX_LOCAL>;

/// Where the weights are wanted: a point, and for a particle of the lattice its lattice
/// coordinate (multi-index, plus 1/2 for a virtual particle), from which the offsets to the
/// source particles are formed exactly, `((m_j + o_j) - q) dx` with one rounding: the weights then
/// depend on the relative position only, so targets that differ by a lattice translation get the
/// same weights to the bit (the step's vector path relies on it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct At<T, const D: usize> {
    /// Position \[m\].
    pub point: [T; D],
    /// Lattice coordinate of a particle of the lattice, `None` for an arbitrary point.
    pub lattice: Option<[T; D]>,
    /// Symmetry planes through the target, one bit per axis (bit `k`: the plane normal to axis
    /// `k`): the support is completed by the mirror images of the source particles across them
    /// instead of growing (see [`At::mirrored`]). 0: none.
    pub mirror: u8,
    /// The kernel's extension to `D` dimensions (radial, the paper's, by default).
    pub shape: KernelShape,
}

impl<T: Real, const D: usize> At<T, D> {
    /// An arbitrary point.
    pub fn point(point: [T; D]) -> Self {
        At {
            point,
            lattice: None,
            mirror: 0,
            shape: KernelShape::Radial,
        }
    }

    /// The same target on the symmetry planes `mask` (bit `k`: the plane normal to axis `k`
    /// through the target). The weights then see the mirror image of every source particle
    /// across each plane (and across both, three, ... at once), so a particle on a symmetry face
    /// keeps the interior's support instead of growing a one-sided one.
    ///
    /// A field is even across a symmetry plane (the image carries its value) or odd (the image
    /// carries minus its value: the velocity normal to the plane and the shear stresses on it).
    /// One weight set serves both because on the plane only one parity matters per axis:
    /// interpolation weights and the gradient's weights along the plane take the images as even,
    /// the gradient's weights normal to plane `k` take the images across `k` as odd. In the
    /// stress-velocity equations every rate that is not prescribed on a symmetry face needs
    /// exactly those: the normal derivative of an odd field (`d v_k / d x_k`, `d sigma_kt / d
    /// x_k`) and the tangential derivatives of even ones; the other derivatives only enter the
    /// rates of the components the face prescribes (`v_k`, `sigma_kt`).
    pub fn mirrored(self, mask: u8) -> Self {
        At { mirror: mask, ..self }
    }

    /// The same target with the kernel of shape `shape` (see [`KernelShape`]).
    pub fn with_shape(self, shape: KernelShape) -> Self {
        At { shape, ..self }
    }

    /// Particle `i` of `set`.
    pub fn particle(lat: &Lattice<T, D>, set: Set, i: usize) -> Self {
        let m = lat.multi_index(set, i);
        let mut q = [T::ZERO; D];
        for k in 0..D {
            q[k] = T::of(m[k] as f64) + offset::<T>(set);
        }
        At {
            point: lat.position(set, i),
            lattice: Some(q),
            mirror: 0,
            shape: KernelShape::Radial,
        }
    }
}

/// Lattice offset of a set: 1/2 for the virtual particles (cell centroids), 0 for the real ones.
fn offset<T: Real>(set: Set) -> T {
    if set == Set::Virtual {
        T::of(0.5)
    } else {
        T::ZERO
    }
}

fn gather<T: Real, const D: usize>(
    lat: &Lattice<T, D>,
    src: Set,
    at: &At<T, D>,
    h: T,
    out: &mut Local<T, D>,
) -> Result<()> {
    out.clear();
    // The ball that holds the support: the support itself (radial) or the box's circumsphere.
    let radius = match at.shape {
        KernelShape::Radial => T::of(kernel::KAPPA) * h,
        KernelShape::Product => T::of(kernel::KAPPA * libm::sqrt(D as f64)) * h,
    };
    let p = &at.point;
    let dx = lat.spacing();
    lat.for_each_within(src, p, radius, |j, xj| {
        let mut d = [T::ZERO; D];
        match &at.lattice {
            Some(q) => {
                let mj = lat.multi_index(src, j);
                for k in 0..D {
                    d[k] = ((T::of(mj[k] as f64) + offset::<T>(src)) - q[k]) * dx[k];
                }
            }
            None => {
                for k in 0..D {
                    d[k] = xj[k] - p[k];
                }
            }
        }
        if at.shape == KernelShape::Radial || kernel::inside(at.shape, &d, h) {
            let v = lat.volume(src, j);
            // An absent particle of a body (no volume) is not a neighbour.
            if lat.body().is_some() && v == T::ZERO {
                return Ok(());
            }
            push_local(out, (j as u32, d, v, 0))
        } else {
            Ok(())
        }
    })?;
    let mirror = at.mirror & axes_mask(D);
    if mirror == 0 {
        return Ok(());
    }
    // Images across every non-empty subset of the planes; a source on a plane is its own image
    // there and is not counted twice. The target lies on the planes, so an image is within the
    // support exactly when its particle is.
    let own = out.len();
    for s in 1..=mirror {
        if s & !mirror != 0 {
            continue;
        }
        for e in 0..own {
            let Some(&(j, d, v, _)) = out.get(e) else {
                break;
            };
            let mut m = d;
            let mut on_plane = false;
            for (k, x) in m.iter_mut().enumerate() {
                if s & bit(k) != 0 {
                    on_plane |= *x == T::ZERO;
                    *x = -*x;
                }
            }
            if !on_plane {
                push_local(out, (j, m, v, s))?;
            }
        }
    }
    Ok(())
}

/// Bit `k` of an axis mask (0 for an axis beyond the eighth).
fn bit(k: usize) -> u8 {
    1u8.checked_shl(k as u32).unwrap_or(0)
}

/// The mask of the first `d` axes.
fn axes_mask(d: usize) -> u8 {
    (0..d).fold(0, |m, k| m | bit(k))
}

fn push_local<T: Real, const D: usize>(out: &mut Local<T, D>, e: (u32, [T; D], T, u8)) -> Result<()> {
    out.push(e).map_err(|_| Error::Capacity {
        what: "neighbours of one particle",
        needed: MAX_LOCAL + 1,
        capacity: MAX_LOCAL,
    })
}

/// Adds `w` to the entry of source `j` in `out` (an image's weight goes to its particle), or
/// appends it.
fn add_out<W: Copy, const M: usize>(
    out: &mut heapless::Vec<(u32, W), M>,
    e: (u32, W),
    add: impl Fn(&mut W, &W),
) -> Result<()> {
    if let Some(slot) = out.iter_mut().find(|(j, _)| *j == e.0) {
        add(&mut slot.1, &e.1);
        return Ok(());
    }
    out.push(e).map_err(|_| Error::Capacity {
        what: "neighbours of one particle",
        needed: M + 1,
        capacity: M,
    })
}

/// The 1-norm (largest column sum of magnitudes) of an `R x R` matrix.
fn norm1<T: Real, const R: usize>(m: &nalgebra::SMatrix<T, R, R>) -> T {
    let mut best = T::ZERO;
    for c in 0..R {
        let mut s = T::ZERO;
        for r in 0..R {
            s += m[(r, c)].r_abs();
        }
        best = best.r_max(s);
    }
    best
}

fn well_conditioned<T: Real>(n: T, ninv: T) -> bool {
    let prod = n * ninv;
    prod.r_finite() && prod > T::ZERO && T::ONE / prod >= T::of(RCOND_MIN)
}

/// Interpolation weights at `at` from the particles of set `src` (eq. 28, in the chosen
/// form), written to `out` as `(source index, weight)`. Returns the smoothing length used.
///
/// # Errors
///
/// [`Error::Capacity`] if the support holds more than [`MAX_LOCAL`] neighbours or `out` more
/// than `M`; [`Error::IllConditioned`] if not even Shepard's weights exist with the largest
/// support (no source particle within it).
pub fn interpolation_weights<T: Real, const D: usize, const M: usize>(
    lat: &Lattice<T, D>,
    src: Set,
    at: &At<T, D>,
    h0: T,
    form: Interpolation,
    out: &mut heapless::Vec<(u32, T), M>,
) -> Result<T> {
    check_h0(h0)?;
    let mut local = Local::<T, D>::new();
    let fit = grow(lat, src, at, h0, &mut local, |local, h| {
        out.clear();
        let ok = match form {
            Interpolation::Shepard => shepard(local, at.shape, h, out)?,
            Interpolation::Linear => linear(local, at.shape, h, out)?,
        };
        Ok(ok.then_some(h))
    })?;
    if let Some(h) = fit {
        return Ok(h);
    }
    // No linear fit is possible even with the largest support (the source set is too small to
    // carry a linear field, e.g. a single virtual particle): fall back to Shepard, still exact for
    // constants, with the smallest support that reaches a neighbour.
    grow(lat, src, at, h0, &mut local, |local, h| {
        out.clear();
        Ok(shepard(local, at.shape, h, out)?.then_some(h))
    })?
    .ok_or(ill_conditioned(src))
}

/// The build's error for a target whose correction matrix stays singular (the target is named
/// by the caller).
fn ill_conditioned(set: Set) -> Error {
    Error::IllConditioned { set, particle: usize::MAX }
}

/// The support growth (module docs, "Deficient supports"): gathers the neighbours of `at` with
/// `h = h0, 1.25 h0, ...` up to `MAX_GROWTH h0` (at most `GROWTH_ATTEMPTS` supports) and returns
/// the first `Some` that `attempt(neighbours, h)` gives, or `None`.
fn grow<T: Real, const D: usize, R>(
    lat: &Lattice<T, D>,
    src: Set,
    at: &At<T, D>,
    h0: T,
    local: &mut Local<T, D>,
    mut attempt: impl FnMut(&Local<T, D>, T) -> Result<Option<R>>,
) -> Result<Option<R>> {
    let mut h = h0;
    for _ in 0..GROWTH_ATTEMPTS {
        gather(lat, src, at, h, local)?;
        if let Some(r) = attempt(local, h)? {
            return Ok(Some(r));
        }
        h *= T::of(GROWTH_STEP);
        if h > T::of(MAX_GROWTH * (1.0 + 1e-9)) * h0 {
            break;
        }
    }
    Ok(None)
}

/// The smoothing length must be a positive, finite, normal number (a denormal or zero `h0` cannot
/// grow, and its kernel values overflow).
fn check_h0<T: Real>(h0: T) -> Result<()> {
    let h = h0.f64();
    if !(h.is_finite() && h > 0.0) {
        return Err(Error::OutOfRange {
            name: "h0",
            requirement: "positive and finite",
        });
    }
    if !(h0 >= T::MIN_NORMAL) || !(T::ONE / h0).r_finite() {
        return Err(Error::OutOfRange {
            name: "h0",
            requirement: "a normal number (not denormal) in the scalar type",
        });
    }
    Ok(())
}

fn push_out<T: Real, const M: usize>(out: &mut heapless::Vec<(u32, T), M>, e: (u32, T)) -> Result<()> {
    out.push(e).map_err(|_| Error::Capacity {
        what: "neighbours of one particle",
        needed: M + 1,
        capacity: M,
    })
}

fn shepard<T: Real, const D: usize, const M: usize>(
    local: &Local<T, D>,
    shape: KernelShape,
    h: T,
    out: &mut heapless::Vec<(u32, T), M>,
) -> Result<bool> {
    let mut sum = T::ZERO;
    for (_, d, v, _) in local.iter() {
        sum += kernel::value_of(shape, d, h) * *v;
    }
    if !(sum > T::ZERO) {
        return Ok(false);
    }
    for (j, d, v, s) in local.iter() {
        let w = kernel::value_of(shape, d, h) * *v / sum;
        if *s == 0 {
            push_out(out, (*j, w))?;
        } else {
            add_out(out, (*j, w), |a, b| *a += *b)?;
        }
    }
    Ok(true)
}

fn linear<T: Real, const D: usize, const M: usize>(
    local: &Local<T, D>,
    shape: KernelShape,
    h: T,
    out: &mut heapless::Vec<(u32, T), M>,
) -> Result<bool> {
    if local.len() < D + 1 {
        return Ok(false);
    }
    // Moment matrix A = sum_j w_j p_j p_j^T, p_j = [1, (x_j - x_i)/h], padded to 4x4 with 1 on
    // the unused diagonal entries.
    let mut a = Matrix4::<T>::zeros();
    for k in (D + 1)..4 {
        a[(k, k)] = T::ONE;
    }
    for (_, d, v, _) in local.iter() {
        let w = kernel::value_of(shape, d, h) * *v;
        let pj = basis(d, h);
        for r in 0..=D {
            for c in 0..=D {
                a[(r, c)] += w * pj[r] * pj[c];
            }
        }
    }
    let Some(inv) = a.try_inverse() else {
        return Ok(false);
    };
    if !well_conditioned(norm1(&a), norm1(&inv)) {
        return Ok(false);
    }
    for (j, d, v, s) in local.iter() {
        let w = kernel::value_of(shape, d, h) * *v;
        let pj = basis(d, h);
        let mut phi = T::ZERO;
        for c in 0..=D {
            phi += inv[(0, c)] * pj[c];
        }
        if *s == 0 {
            push_out(out, (*j, w * phi))?;
        } else {
            add_out(out, (*j, w * phi), |a, b| *a += *b)?;
        }
    }
    Ok(true)
}

fn basis<T: Real, const D: usize>(d: &[T; D], h: T) -> [T; 4] {
    let mut p = [T::ZERO; 4];
    p[0] = T::ONE;
    for k in 0..D {
        p[k + 1] = d[k] / h;
    }
    p
}

/// Gradient weights at `at` from set `src` (eq. 29-30): `out` gets `(j, g_ij)`, the return
/// value is the own weight `-sum_j g_ij` for the difference form (zero for the printed form).
///
/// # Errors
///
/// [`Error::Capacity`] if the support holds more than [`MAX_LOCAL`] neighbours or `out` more
/// than `M`; [`Error::IllConditioned`] if the correction matrix of eq. 30 stays singular with the
/// largest support.
pub fn gradient_weights<T: Real, const D: usize, const M: usize>(
    lat: &Lattice<T, D>,
    src: Set,
    at: &At<T, D>,
    h0: T,
    form: Gradient,
    out: &mut heapless::Vec<(u32, [T; D]), M>,
) -> Result<[T; D]> {
    check_h0(h0)?;
    let mut local = Local::<T, D>::new();
    grow(lat, src, at, h0, &mut local, |local, h| {
        out.clear();
        gradient_at(local, at.shape, h, form, out)
    })?
    .ok_or(ill_conditioned(src))
}

fn gradient_at<T: Real, const D: usize, const M: usize>(
    local: &Local<T, D>,
    shape: KernelShape,
    h: T,
    form: Gradient,
    out: &mut heapless::Vec<(u32, [T; D]), M>,
) -> Result<Option<[T; D]>> {
    if local.len() < D {
        return Ok(None);
    }
    // Eq. 30: M = sum_j grad_i W_ij V_j (x) (x_j - x_i), padded to 3x3; C = M^-1.
    // (The printed X_ij = x_i - x_j with grad W w.r.t. x_j gives the same matrix.)
    let mut m = Matrix3::<T>::zeros();
    for k in D..3 {
        m[(k, k)] = T::ONE;
    }
    for (_, d, v, _) in local.iter() {
        let neg = neg(d);
        let g = kernel::gradient_of(shape, &neg, h);
        for r in 0..D {
            for c in 0..D {
                m[(r, c)] += g[r] * *v * d[c];
            }
        }
    }
    let Some(cinv) = m.try_inverse() else {
        return Ok(None);
    };
    if !well_conditioned(norm1(&m), norm1(&cinv)) {
        return Ok(None);
    }
    let mut own = [T::ZERO; D];
    for (j, d, v, s) in local.iter() {
        let g = kernel::gradient_of(shape, &neg(d), h);
        let mut gw = [T::ZERO; D];
        for r in 0..D {
            for c in 0..D {
                gw[r] += cinv[(r, c)] * g[c] * *v;
            }
            own[r] -= gw[r];
        }
        if *s == 0 {
            out.push((*j, gw)).map_err(|_| Error::Capacity {
                what: "neighbours of one particle",
                needed: M + 1,
                capacity: M,
            })?;
        } else {
            // An image across plane k enters the weights along k as an odd field's image and
            // the others as an even field's (see `At::mirrored`).
            for (r, x) in gw.iter_mut().enumerate() {
                if s & bit(r) != 0 {
                    *x = -*x;
                }
            }
            add_out(out, (*j, gw), |a, b| {
                for (x, y) in a.iter_mut().zip(b.iter()) {
                    *x += *y;
                }
            })?;
        }
    }
    Ok(Some(match form {
        Gradient::Difference => own,
        Gradient::Printed => [T::ZERO; D],
    }))
}

fn neg<T: Real, const D: usize>(d: &[T; D]) -> [T; D] {
    let mut n = *d;
    for x in n.iter_mut() {
        *x = -*x;
    }
    n
}

/// A visitor of an operator's rows: `row(target, neighbour weights)`, target by target.
type Visit<'a, W> = &'a mut dyn FnMut(usize, &[(u32, W)]) -> Result<()>;

/// Fills `stencil` with the rows `rows(n, row)` passes to `row` for the first `n` of `len`
/// targets: the build of [`InterpolationOp`] and of [`GradientOp`].
fn fill<W: Copy, const N: usize, const E: usize>(stencil: &mut Stencil<W, N, E>, len: usize, rows: impl FnOnce(usize, Visit<'_, W>) -> Result<()>) -> Result<()> {
    let n = targets::<N>(len)?;
    let mut fill = Filler::new(stencil);
    rows(n, &mut |_, w| {
        for &(j, wj) in w {
            fill.push(j as usize, wj);
        }
        fill.end_row()
    })?;
    fill.finish()
}

/// The entries of the rows `rows(len, row)` passes to `row`, without storing them: the
/// `entries_for` of [`InterpolationOp`] and of [`GradientOp`].
fn entries<W>(len: usize, rows: impl FnOnce(usize, Visit<'_, W>) -> Result<()>) -> Result<usize> {
    let mut total = 0;
    rows(len, &mut |_, w| {
        total += w.len();
        Ok(())
    })?;
    Ok(total)
}

/// Precomputed interpolation from set `src` to the particles of set `dst`.
#[derive(Debug, Clone, bytemuck::Zeroable)]
pub struct InterpolationOp<T: Real, const N: usize, const E: usize> {
    /// Neighbours and weights.
    pub stencil: Stencil<T, N, E>,
}

impl<T: Real, const N: usize, const E: usize> InterpolationOp<T, N, E> {
    /// Empty operator.
    pub const fn new() -> Self {
        InterpolationOp {
            stencil: Stencil::new(T::ZERO),
        }
    }

    /// Builds the weights for every particle of `dst` from the particles of `src`.
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] if `dst` has more than `N` particles or the weights need more than `E`
    /// entries (the error names the exact number needed); [`interpolation_weights`]'s errors,
    /// with the target particle named.
    pub fn build<const D: usize>(&mut self, lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Interpolation) -> Result<()> {
        self.build_mirrored(lat, src, dst, h0, form, KernelShape::Radial, |_| 0)
    }

    /// [`InterpolationOp::build`] with the kernel of shape `shape` ([`KernelShape`]) and target
    /// `i` on the symmetry planes `mirror(i)` (see [`At::mirrored`]).
    ///
    /// # Errors
    ///
    /// As [`InterpolationOp::build`].
    #[allow(clippy::too_many_arguments)]
    pub fn build_mirrored<const D: usize>(&mut self, lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Interpolation, shape: KernelShape, mirror: impl Fn(usize) -> u8) -> Result<()> {
        fill(&mut self.stencil, lat.len(dst), |n, row| interpolation_rows(lat, (src, dst, n), h0, form, shape, mirror, row))
    }

    /// The entries [`InterpolationOp::build`] stores for these arguments, without storing them
    /// (the same weights are computed, so this costs as much as the build).
    ///
    /// # Errors
    ///
    /// [`interpolation_weights`]'s errors, with the target particle named.
    pub fn entries_for<const D: usize>(lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Interpolation) -> Result<usize> {
        Self::entries_for_mirrored(lat, src, dst, h0, form, KernelShape::Radial, |_| 0)
    }

    /// [`InterpolationOp::entries_for`] of [`InterpolationOp::build_mirrored`].
    ///
    /// # Errors
    ///
    /// As [`InterpolationOp::entries_for`].
    pub fn entries_for_mirrored<const D: usize>(lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Interpolation, shape: KernelShape, mirror: impl Fn(usize) -> u8) -> Result<usize> {
        entries(lat.len(dst), |n, row| interpolation_rows(lat, (src, dst, n), h0, form, shape, mirror, row))
    }

    /// `sum_j w_ij f(j)` for target `i`.
    #[inline]
    pub fn apply(&self, i: usize, mut f: impl FnMut(usize) -> T) -> T {
        let (ix, w) = self.stencil.row(i);
        let mut s = T::ZERO;
        for (&j, &wj) in ix.iter().zip(w.iter()) {
            s += wj * f(j as usize);
        }
        s
    }
}

impl<T: Real, const N: usize, const E: usize> Default for InterpolationOp<T, N, E> {
    fn default() -> Self {
        Self::new()
    }
}

/// Precomputed gradient from set `src` to the particles of set `dst`:
/// `grad f_i = sum_j g_ij f_j + own_i f_i`.
#[derive(Debug, Clone, bytemuck::Zeroable)]
pub struct GradientOp<T: Real, const D: usize, const N: usize, const E: usize> {
    /// Neighbours and weight vectors `g_ij`.
    pub stencil: Stencil<[T; D], N, E>,
    /// Own weight `-sum_j g_ij` per target (zero for the printed form).
    pub own: [[T; D]; N],
}

impl<T: Real, const D: usize, const N: usize, const E: usize> GradientOp<T, D, N, E> {
    /// Empty operator.
    pub const fn new() -> Self {
        GradientOp {
            stencil: Stencil::new([T::ZERO; D]),
            own: [[T::ZERO; D]; N],
        }
    }

    /// Builds the weights for every particle of `dst` from the particles of `src`.
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] if `dst` has more than `N` particles or the weights need more than `E`
    /// entries (the error names the exact number needed); [`gradient_weights`]'s errors, with
    /// the target particle named.
    pub fn build(&mut self, lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Gradient) -> Result<()> {
        self.build_mirrored(lat, src, dst, h0, form, KernelShape::Radial, |_| 0)
    }

    /// [`GradientOp::build`] with the kernel of shape `shape` ([`KernelShape`]) and target `i`
    /// on the symmetry planes `mirror(i)` (see [`At::mirrored`]).
    ///
    /// # Errors
    ///
    /// As [`GradientOp::build`].
    #[allow(clippy::too_many_arguments)]
    pub fn build_mirrored(&mut self, lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Gradient, shape: KernelShape, mirror: impl Fn(usize) -> u8) -> Result<()> {
        let own_weights = &mut self.own;
        fill(&mut self.stencil, lat.len(dst), |n, row| {
            gradient_rows(lat, (src, dst, n), h0, form, shape, mirror, |i, own, w| {
                if let Some(o) = own_weights.get_mut(i) {
                    *o = own;
                }
                row(i, w)
            })
        })
    }

    /// The entries [`GradientOp::build`] stores for these arguments, without storing them (the
    /// same weights are computed, so this costs as much as the build).
    ///
    /// # Errors
    ///
    /// [`gradient_weights`]'s errors, with the target particle named.
    pub fn entries_for(lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Gradient) -> Result<usize> {
        Self::entries_for_mirrored(lat, src, dst, h0, form, KernelShape::Radial, |_| 0)
    }

    /// [`GradientOp::entries_for`] of [`GradientOp::build_mirrored`].
    ///
    /// # Errors
    ///
    /// As [`GradientOp::entries_for`].
    pub fn entries_for_mirrored(lat: &Lattice<T, D>, src: Set, dst: Set, h0: T, form: Gradient, shape: KernelShape, mirror: impl Fn(usize) -> u8) -> Result<usize> {
        entries(lat.len(dst), |n, row| gradient_rows(lat, (src, dst, n), h0, form, shape, mirror, |i, _, w| row(i, w)))
    }

    /// Gradient at target `i` of the field `f`, given the target's own value `fi`.
    #[inline]
    pub fn apply(&self, i: usize, fi: T, mut f: impl FnMut(usize) -> T) -> [T; D] {
        let (ix, w) = self.stencil.row(i);
        let mut g = [T::ZERO; D];
        if let Some(o) = self.own.get(i) {
            for k in 0..D {
                g[k] = o[k] * fi;
            }
        }
        for (&j, wj) in ix.iter().zip(w.iter()) {
            let fj = f(j as usize);
            for k in 0..D {
                g[k] += wj[k] * fj;
            }
        }
        g
    }
}

impl<T: Real, const N: usize, const E: usize> InterpolationOp<T, N, E> {
    /// [`Stencil::shifted`] with bitwise-equal weights.
    pub fn shifted(&self, t: usize) -> bool {
        self.stencil.shifted(t, |a, b| same_bits(*a, *b))
    }
}

impl<T: Real, const D: usize, const N: usize, const E: usize> GradientOp<T, D, N, E> {
    /// [`Stencil::shifted`] with bitwise-equal weight vectors and own weights.
    pub fn shifted(&self, t: usize) -> bool {
        let own = match (t.checked_sub(1).and_then(|p| self.own.get(p)), self.own.get(t)) {
            (Some(a), Some(b)) => a.iter().zip(b.iter()).all(|(x, y)| same_bits(*x, *y)),
            _ => false,
        };
        own && self.stencil.shifted(t, |a, b| a.iter().zip(b.iter()).all(|(x, y)| same_bits(*x, *y)))
    }
}

/// Equal to the bit (`0.0` and `-0.0` differ).
fn same_bits<T: Real>(a: T, b: T) -> bool {
    a.f64().to_bits() == b.f64().to_bits()
}

impl<T: Real, const D: usize, const N: usize, const E: usize> Default for GradientOp<T, D, N, E> {
    fn default() -> Self {
        Self::new()
    }
}

/// Calls `row(i, weights)` with the interpolation weights of each of the first `n` targets of
/// `dst` in order (kernel `shape`, target `i` on the symmetry planes `mirror(i)`): the one loop behind every
/// build and count of interpolation operators, whatever their storage.
pub(crate) fn interpolation_rows<T: Real, const D: usize>(
    lat: &Lattice<T, D>,
    (src, dst, n): (Set, Set, usize),
    h0: T,
    form: Interpolation,
    shape: KernelShape,
    mirror: impl Fn(usize) -> u8,
    mut row: impl FnMut(usize, &[(u32, T)]) -> Result<()>,
) -> Result<()> {
    let mut w = heapless::Vec::<(u32, T), MAX_LOCAL>::new();
    for i in 0..n {
        // An absent target of a body has an empty row: its values stay zero.
        if !lat.present(dst, i) {
            row(i, &[])?;
            continue;
        }
        let p = At::particle(lat, dst, i).mirrored(mirror(i)).with_shape(shape);
        interpolation_weights(lat, src, &p, h0, form, &mut w).map_err(|e| at(e, dst, i))?;
        row(i, &w)?;
    }
    Ok(())
}

/// As [`interpolation_rows`] for the gradient: `row(i, own weight, neighbour weights)`.
pub(crate) fn gradient_rows<T: Real, const D: usize>(
    lat: &Lattice<T, D>,
    (src, dst, n): (Set, Set, usize),
    h0: T,
    form: Gradient,
    shape: KernelShape,
    mirror: impl Fn(usize) -> u8,
    mut row: impl FnMut(usize, [T; D], &[(u32, [T; D])]) -> Result<()>,
) -> Result<()> {
    let mut w = heapless::Vec::<(u32, [T; D]), MAX_LOCAL>::new();
    for i in 0..n {
        if !lat.present(dst, i) {
            row(i, [T::ZERO; D], &[])?;
            continue;
        }
        let p = At::particle(lat, dst, i).mirrored(mirror(i)).with_shape(shape);
        let own = gradient_weights(lat, src, &p, h0, form, &mut w).map_err(|e| at(e, dst, i))?;
        row(i, own, &w)?;
    }
    Ok(())
}

/// `n` if `n` targets fit the capacity `N`.
pub(crate) fn targets<const N: usize>(n: usize) -> Result<usize> {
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
