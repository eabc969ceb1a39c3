//! The conditions ([`Condition`]: a [`Component`] prescribed on a face or part of it) and the
//! [`Boundary`] of a problem that holds them, checks them and applies them.

use super::time::TimeFunction;
use crate::domain::lattice::{snap, voronoi_cell, Face, Lattice};
use crate::error::{positive, Error, Result};
use crate::state::{stress_index, Fields};
use crate::{Real, Set};

/// Most conditions one problem may hold (one bit each in a particle's condition mask).
pub const MAX_CONDITIONS: usize = 32;

/// The component a condition prescribes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    /// Velocity along axis `k` \[m/s\].
    Velocity(u8),
    /// Stress component `k` in the layout `xx, yy, zz, xy, yz, zx` \[Pa\], tension positive.
    Stress(u8),
    /// The characteristic (absorbing) condition of the pair velocity `v_b` / traction
    /// `t_b = n sigma_ab` (`a` the face's axis, `n = +-1` its outward normal, `b` this axis):
    /// the outgoing characteristic `w = t_b - Z v_b` of the particle's own state is kept and the
    /// incoming one `t_b + Z v_b` set to zero, i.e. `t_b = w / 2`, `v_b = -w / (2 Z)`. The
    /// condition's value is the impedance `Z` \[Pa s/m\] (a positive constant): `rho c_p` for
    /// `b = a`, `rho c_s` for a shear pair.
    Absorbing(u8),
    /// The traction on the body's surface ([`Face::SURFACE`]) in its local frame, with the
    /// outward normal `n` of [`Lattice::surface_normal`]: `sigma . n = value n` (a normal
    /// traction, tension positive: `-value` is a pressure; `0` a free surface), no shear. The
    /// stress becomes `P sigma P + value n n` with `P = I - n n`: the components in the
    /// tangent plane are kept.
    ///
    /// On part of the surface ([`Condition::part`]) the value is scaled by the particle's share
    /// of the part ([`Lattice::surface_share`]), and conditions on parts add up: the first
    /// surface traction that reaches a particle in the order of the conditions sets
    /// `P sigma P + share value n n`, a later one on another part adds its `share value n n`
    /// (a particle where two loaded parts meet carries both shares). A condition on the whole
    /// surface always sets.
    Surface,
    /// 2D: the tangential traction on the body's surface along `s = (-n_y, n_x)` (the normal
    /// turned counter-clockwise), value times the particle's share of the part: adds
    /// `share value (n s + s n)` to the stress, after the surface traction set by an earlier
    /// [`Component::Surface`] condition on the particle (without one, the traction is first
    /// set to zero). The force on the body is `value s` per unit area.
    SurfaceShear,
    /// The tangential traction on the body's surface becomes zero, its normal traction is kept:
    /// `sigma <- sigma - (n tau + tau n)`, `tau = P sigma n` (a surface whose normal velocity is
    /// prescribed and whose tangential motion is free). Takes no value (zero).
    SurfaceSlip,
    /// The velocity on the body's surface in its local frame: `0` along the outward normal
    /// (`v . n = value`: negative pushes into the body), `1` (2D) along `s = (-n_y, n_x)`. The
    /// other components are kept.
    SurfaceVelocity(u8),
    /// The characteristic (absorbing) condition on the body's surface in its local frame, as
    /// [`Component::Absorbing`] on a face: `0` the normal pair (traction `n . sigma . n`,
    /// velocity `v . n`, impedance `rho c_p`), `1` the tangential pair (the tangential traction
    /// `P sigma n` and velocity `P v` as vectors, impedance `rho c_s`). The outgoing
    /// characteristic `t - Z v` of the particle's own state is kept and the incoming one set to
    /// zero.
    SurfaceAbsorbing(u8),
}

/// [`Condition::part`] of a condition on the whole body's surface (every primitive).
pub const ALL_PARTS: u16 = u16::MAX;

/// The traction vector `sigma . n` (stress layout `xx, yy, zz, xy, yz, zx`).
fn traction<T: Real>(n: &[T; 3], s: &[T; 6]) -> [T; 3] {
    let mut t = [T::ZERO; 3];
    for (a, ta) in t.iter_mut().enumerate() {
        for (b, nb) in n.iter().enumerate() {
            *ta += s.get(stress_index(a, b)).copied().unwrap_or(T::ZERO) * *nb;
        }
    }
    t
}

/// `s <- s + v (a b + b a) / 2` (`a b` the outer product; symmetric): with `a = b = n`,
/// `v n n`.
fn add_outer<T: Real>(a: &[T; 3], b: &[T; 3], v: T, s: &mut [T; 6]) {
    let half = T::of(0.5);
    for (x, y) in [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)] {
        let (Some(&ax), Some(&ay), Some(&bx), Some(&by)) = (a.get(x), a.get(y), b.get(x), b.get(y)) else {
            continue;
        };
        let d = half * v * (ax * by + bx * ay);
        if d == T::ZERO {
            continue;
        }
        if let Some(slot) = s.get_mut(stress_index(x, y)) {
            *slot += d;
        }
    }
}

/// The tangent `s = (-n_y, n_x)` of a 2D surface (the normal turned counter-clockwise).
fn tangent<T: Real>(n: &[T; 3]) -> [T; 3] {
    [-n[1], n[0], T::ZERO]
}

fn dot3<T: Real>(a: &[T; 3], b: &[T; 3]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}


/// `s <- P s P + t n n` with `P = I - n n` (the stress layout `xx, yy, zz, xy, yz, zx`): the
/// traction on the plane of normal `n` becomes `t n`, the stress in that plane is kept.
#[inline(never)]
fn surface_traction<T: Real>(n: &[T; 3], t: T, s: &mut [T; 6]) {
    let idx = |a: usize, b: usize| stress_index(a, b);
    let full = |s: &[T; 6], a: usize, b: usize| s.get(idx(a, b)).copied().unwrap_or(T::ZERO);
    let nk = |a: usize| n.get(a).copied().unwrap_or(T::ZERO);
    let p = |a: usize, b: usize| if a == b { T::ONE - nk(a) * nk(b) } else { -(nk(a) * nk(b)) };
    let mut o = [T::ZERO; 6];
    for (a, b) in [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)] {
        let mut x = T::ZERO;
        for c in 0..3 {
            for d in 0..3 {
                x += p(a, c) * full(s, c, d) * p(d, b);
            }
        }
        if let Some(slot) = o.get_mut(idx(a, b)) {
            *slot = x + t * nk(a) * nk(b);
        }
    }
    *s = o;
}

/// One prescribed component on one face, or on part of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition<T> {
    /// The face whose real particles are constrained.
    pub face: Face,
    /// The prescribed component.
    pub component: Component,
    /// Its value in time.
    pub value: TimeFunction<T>,
    /// The part of the face: `[lo, hi]` (reference coordinates \[m\], ends included) along the
    /// face's first and second other axis in increasing order (for a face of axis 1 in 3D: x,
    /// then z). Unused entries and the whole face: `[-inf, inf]`. A particle is inside when its
    /// coordinate is within `1e-6` spacings of the interval.
    pub range: [[T; 2]; 2],
    /// A fill condition applies only on the particles of its face that no other (non-fill)
    /// condition of the same face reaches: the rest of a partly loaded face (a host's implicit
    /// free faces; on [`Face::SURFACE`], the rest of a body's surface that named parts leave).
    pub fill: bool,
    /// On [`Face::SURFACE`]: the primitives of the body's shape whose surface the condition
    /// acts on, bit `k` for node `k` of [`Lattice::body`] (a [`crate::shape::Node::Leaf`]);
    /// [`ALL_PARTS`] (the default) for the whole surface. A real particle belongs to the part
    /// of the primitive whose surface is nearest to it ([`Lattice::surface_leaf`]); a traction
    /// ([`Component::Surface`], [`Component::SurfaceShear`]) also reaches the particles whose
    /// Voronoi cell holds some of the part's surface ([`Lattice::surface_share`] above 0), with
    /// that share. Unused on the faces of the box.
    pub part: u16,
}

impl<T: Real> Condition<T> {
    /// A condition on the whole face.
    pub fn new(face: Face, component: Component, value: TimeFunction<T>) -> Self {
        let inf = T::of(f64::INFINITY);
        Condition {
            face,
            component,
            value,
            range: [[-inf, inf]; 2],
            fill: false,
            part: ALL_PARTS,
        }
    }

    /// A condition on the part `part` of the body's surface ([`Condition::part`]).
    pub fn on_surface(part: u16, component: Component, value: TimeFunction<T>) -> Self {
        let mut c = Condition::new(Face::SURFACE, component, value);
        c.part = part;
        c
    }

    /// `true` for the components that prescribe a traction on the body's surface (scaled by a
    /// particle's share of the part).
    fn is_surface_load(&self) -> bool {
        matches!(self.component, Component::Surface | Component::SurfaceShear)
    }

    /// The share of real particle `i` in this condition's part of the body's surface
    /// ([`Lattice::surface_share`]; 1 on the whole surface).
    fn surface_share<const D: usize>(&self, lat: &Lattice<T, D>, i: usize) -> T {
        if self.part == ALL_PARTS {
            T::ONE
        } else {
            let f = lat.surface_share(i, self.part);
            if f == 1.0 {
                T::ONE
            } else {
                T::of(f)
            }
        }
    }

    /// `true` if this condition is on part of its face ([`Condition::range`] not the whole).
    #[inline(always)]
    pub fn is_partial(&self) -> bool {
        self.range.iter().any(|r| r[0] > T::of(f64::MIN) || r[1] < T::of(f64::MAX))
    }

    /// The share of real particle `i`'s part of the face (its Voronoi cell's face, within the
    /// box) that this condition's range covers, from 0 to 1: 1 on a whole face. A prescribed
    /// stress on part of a face is scaled by it, so that a traction `t` on a patch acts as the
    /// force `t` times the patch's area (the particles at the patch's edges carry their share).
    #[inline(never)]
    pub fn share<const D: usize>(&self, lat: &Lattice<T, D>, i: usize) -> T {
        if !self.is_partial() {
            return T::ONE;
        }
        let (cell_lo, cell_hi) = voronoi_cell(lat, Set::Real, i);
        let a = self.face.axis as usize;
        let mut share = 1.0;
        let mut slot = 0;
        for j in 0..D {
            if j == a {
                continue;
            }
            let Some(&[lo, hi]) = self.range.get(slot) else {
                break;
            };
            slot += 1;
            let (l, r) = (cell_lo[j], cell_hi[j]);
            if r <= l {
                return T::ZERO;
            }
            share *= ((r.min(hi.f64()) - l.max(lo.f64())).max(0.0) / (r - l)).min(1.0);
        }
        // A cell the range covers up to the rounding of its ends gets exactly 1 (and half a
        // cell exactly 1/2).
        T::of(snap(share))
    }

    /// `true` if real particle `i` of `lat` is on this condition's face and within its range (a
    /// prescribed stress on part of a face: its share of the face overlaps the range,
    /// [`Condition::share`]).
    pub fn reaches<const D: usize>(&self, lat: &Lattice<T, D>, i: usize) -> bool {
        if self.face == Face::SURFACE {
            if !lat.on_surface(i) {
                return false;
            }
            if self.part == ALL_PARTS {
                return true;
            }
            if lat.surface_leaf(i).is_some_and(|l| self.part >> (l as u32 & 15) & 1 == 1) {
                return true;
            }
            return self.is_surface_load() && lat.surface_share(i, self.part) > 0.0;
        }
        if !lat.on_face(i, self.face) || !lat.present(Set::Real, i) {
            return false;
        }
        if matches!(self.component, Component::Stress(_)) && self.is_partial() {
            return self.share(lat, i) > T::ZERO;
        }
        let x = lat.position(Set::Real, i);
        let h = lat.spacing();
        let a = self.face.axis as usize;
        let mut slot = 0;
        for j in 0..D {
            if j == a {
                continue;
            }
            let Some(&[lo, hi]) = self.range.get(slot) else {
                break;
            };
            let tol = T::of(1e-6) * h[j];
            if !(x[j] >= lo - tol && x[j] <= hi + tol) {
                return false;
            }
            slot += 1;
        }
        true
    }
}

/// The boundary conditions of a problem: prescribed velocity and stress components on the
/// lattice's faces, each a [`TimeFunction`]. Later conditions win where two prescribe the same
/// component of the same particle.
///
/// # Examples
///
/// The paper's half specimen (section 4.2): symmetry axis at `x = 0`, free side at `x = width`,
/// top pressed down with 1 m/s for 8 ms without shear, bottom fixed (last, so it holds at the
/// bottom corners).
///
/// ```
/// use tsph::{Boundary, Face, TimeFunction};
///
/// let mut b = Boundary::<f64>::new();
/// b.symmetry(Face::low(0), 2)?
///     .traction_free(Face::high(0), 2)?
///     .velocity(Face::high(1), 1, TimeFunction::Pulse { value: -1.0, duration: 8e-3 })?
///     .stress(Face::high(1), 3, TimeFunction::Constant(0.0))?
///     .fixed(Face::low(1), 2)?;
/// b.validate::<2>()?;
/// assert_eq!(b.conditions().len(), 8);
/// # Ok::<(), tsph::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary<T> {
    conditions: heapless::Vec<Condition<T>, MAX_CONDITIONS>,
    damping: T,
    extrapolate: bool,
}

impl<T: Real> Default for Boundary<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> Boundary<T> {
    /// No conditions: every face is traction free in the weak sense of the scheme (nothing is
    /// prescribed).
    pub const fn new() -> Self {
        Boundary {
            conditions: heapless::Vec::new(),
            damping: T::ZERO,
            extrapolate: false,
        }
    }

    /// Surface tractions extrapolated to the particles' nodes ([`Component::Surface`]): a
    /// surface particle lies up to about half a spacing off the body's surface (the lattice
    /// nodes are not moved onto it), and with this option its normal stress is not the
    /// traction `t` itself but the traction carried to the node by the normal stress gradient
    /// of static equilibrium at a curved surface, `sigma_nn = t + delta (K : sigma - tr(K) t)`
    /// (`delta` the node's signed distance from the surface, positive outside the body, `K`
    /// the surface's curvature tensor, [`Lattice::surface_offset`]): exact to second order in
    /// `delta` for a static field with a uniform traction, zero on flat surfaces. Off (the
    /// default): `sigma_nn = t` at the node.
    pub fn extrapolate_surface(&mut self, on: bool) -> &mut Self {
        self.extrapolate = on;
        self
    }

    /// `true` if surface tractions are extrapolated ([`Boundary::extrapolate_surface`]).
    pub fn extrapolates_surface(&self) -> bool {
        self.extrapolate
    }

    /// Mass-proportional damping of rate `rate` \[1/s\] (dynamic relaxation): the body force
    /// `-rho rate v` on every particle, so that a slowly loaded body settles to its static
    /// state. The step applies it exactly, after the two Taylor steps: every real particle's
    /// velocity is multiplied by `exp(-rate dt)`, then the prescribed velocities are set again.
    /// A mode of angular frequency `omega` is critically damped at `rate = 2 omega`; the
    /// lowest mode of a body settles fastest near that value. 0 (the default) is no damping
    /// and computes exactly what a problem without it computes.
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] (`damping`) unless `rate` is finite and
    /// zero or positive.
    pub fn damping(&mut self, rate: T) -> Result<&mut Self> {
        if !rate.is_finite() {
            return Err(Error::NonFinite { name: "damping" });
        }
        if rate < T::ZERO {
            return Err(Error::OutOfRange { name: "damping", requirement: "zero or positive [1/s]" });
        }
        self.damping = rate;
        Ok(self)
    }

    /// The damping rate of [`Boundary::damping`] \[1/s\] (0: none).
    pub fn damping_rate(&self) -> T {
        self.damping
    }

    /// Sets the prescribed velocities at time `t` on the real particles stored packed, and
    /// nothing else (after the damping has scaled every velocity).
    ///
    /// `masks` are the particles' condition masks ([`Boundary::mask_of`]), as the workspace
    /// keeps them.
    pub(crate) fn reapply_velocities<const D: usize>(&self, lat: &Lattice<T, D>, t: T, particles: &mut [crate::state::Packed<T, D>], masks: &[u32]) {
        if !self.conditions.iter().any(|c| matches!(c.component, Component::Velocity(_) | Component::SurfaceVelocity(_))) {
            return;
        }
        let values = self.values(|f| f.at(t));
        for (i, p) in particles.iter_mut().enumerate() {
            let mask = masks.get(i).copied().unwrap_or(0);
            if mask == 0 {
                continue;
            }
            let mut f = p.unpack();
            let mut changed = false;
            let mut normal: Option<[T; 3]> = None;
            for (k, (c, &value)) in self.conditions.iter().zip(values.iter()).enumerate() {
                if mask & (1u32 << (k as u32 & 31)) == 0 {
                    continue;
                }
                match c.component {
                    Component::Velocity(a) => {
                        if let Some(x) = f.v.get_mut(a as usize) {
                            *x = value;
                            changed = true;
                        }
                    }
                    Component::SurfaceVelocity(a) => {
                        let n = *normal.get_or_insert_with(|| lat.surface_normal(i));
                        surface_velocity(&n, a, value, &mut f.v);
                        changed = true;
                    }
                    _ => {}
                }
            }
            if changed {
                *p = crate::state::Packed::pack(&f);
            }
        }
    }

    /// Adds one condition.
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] if the time function's value or duration is
    /// not finite (a pulse's duration must be zero or positive); [`Error::Capacity`] if the
    /// boundary already holds `MAX_CONDITIONS` conditions.
    pub fn push(&mut self, c: Condition<T>) -> Result<&mut Self> {
        c.value.validate()?;
        if let Component::Absorbing(_) = c.component {
            match c.value {
                TimeFunction::Constant(z) => {
                    positive("impedance", z)?;
                }
                _ => {
                    return Err(Error::Invalid {
                        what: "an absorbing condition's value is its impedance, a constant",
                    })
                }
            }
        }
        for r in c.range.iter() {
            if !(r[0] <= r[1]) {
                return Err(Error::OutOfRange {
                    name: "range",
                    requirement: "an interval [lo, hi] with lo <= hi",
                });
            }
        }
        self.conditions.push(c).map_err(|_| Error::Capacity {
            what: "boundary conditions",
            needed: MAX_CONDITIONS + 1,
            capacity: MAX_CONDITIONS,
        })?;
        Ok(self)
    }

    /// Prescribes velocity component `axis` on `face`.
    ///
    /// # Errors
    ///
    /// As [`Boundary::push`].
    pub fn velocity(&mut self, face: Face, axis: u8, value: TimeFunction<T>) -> Result<&mut Self> {
        self.push(Condition::new(face, Component::Velocity(axis), value))
    }

    /// Prescribes stress component `index` (layout `xx, yy, zz, xy, yz, zx`) on `face`.
    ///
    /// # Errors
    ///
    /// As [`Boundary::push`].
    pub fn stress(&mut self, face: Face, index: u8, value: TimeFunction<T>) -> Result<&mut Self> {
        self.push(Condition::new(face, Component::Stress(index), value))
    }

    /// Fixed face: every velocity component is zero (`d` = dimension).
    ///
    /// # Errors
    ///
    /// As [`Boundary::push`] (one condition per velocity component).
    pub fn fixed(&mut self, face: Face, d: usize) -> Result<&mut Self> {
        for a in 0..d {
            self.velocity(face, a as u8, TimeFunction::Constant(T::ZERO))?;
        }
        Ok(self)
    }

    /// Symmetry plane: normal velocity and shear stresses on the face are zero.
    ///
    /// # Errors
    ///
    /// As [`Boundary::push`] (one condition for the normal velocity, one per shear stress).
    pub fn symmetry(&mut self, face: Face, d: usize) -> Result<&mut Self> {
        let a = face.axis as usize;
        self.velocity(face, face.axis, TimeFunction::Constant(T::ZERO))?;
        for b in (0..d).filter(|&b| b != a) {
            self.stress(face, stress_index(a, b) as u8, TimeFunction::Constant(T::ZERO))?;
        }
        Ok(self)
    }

    /// Traction-free face: normal and shear stresses on the face are zero.
    ///
    /// # Errors
    ///
    /// As [`Boundary::push`] (one condition per stress component on the face).
    pub fn traction_free(&mut self, face: Face, d: usize) -> Result<&mut Self> {
        let a = face.axis as usize;
        for b in 0..d {
            self.stress(face, stress_index(a, b) as u8, TimeFunction::Constant(T::ZERO))?;
        }
        Ok(self)
    }

    /// The traction on the body's surface ([`Face::SURFACE`], [`Component::Surface`]):
    /// `sigma . n = value n` on every surface particle, in its local frame; `Constant(0)` makes
    /// the surface free.
    ///
    /// # Errors
    ///
    /// As [`Boundary::push`].
    pub fn surface(&mut self, value: TimeFunction<T>) -> Result<&mut Self> {
        self.push(Condition::new(Face::SURFACE, Component::Surface, value))
    }

    /// Absorbing (non-reflecting) face of a body of `material` in dimension `d`: the
    /// characteristic condition `sigma_n = -rho c_p v_n`, `tau = -rho c_s v_t` (`n` the outward
    /// normal), imposed by keeping the outgoing characteristics of each face particle's own state
    /// ([`Component::Absorbing`]). `c_p` is the longitudinal speed of the dimension
    /// ([`crate::Material::wave_speed`]; `sqrt(E / rho)` in 1D), `c_s = sqrt(G / rho)`.
    ///
    /// For a plane wave hitting the face at normal incidence this is exact: the wave leaves with
    /// no reflection. At oblique incidence the condition is the first-order (Lysmer-Kuhlemeyer)
    /// viscous boundary: a P or S wave arriving at angle `theta` from the normal is partly
    /// reflected (and converted), by an amount that grows with `theta` and is total at grazing
    /// incidence (for Poisson's ratio 1/4, plane waves: a P wave less than 2 % up to 30 degrees,
    /// an S wave 10 % at 22 degrees; docs/case-files.md, "Lamb's problem"); surface waves are not
    /// absorbed exactly.
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] when the conditions would exceed [`MAX_CONDITIONS`];
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] for an impedance that is not positive and
    /// finite.
    pub fn absorbing(&mut self, face: Face, d: usize, material: &crate::Material<T>) -> Result<&mut Self> {
        let zp = material.density * material.wave_speed(d);
        let zs = (material.density * material.shear_modulus()).r_sqrt();
        let a = face.axis as usize;
        for b in 0..d {
            let z = if b == a { zp } else { zs };
            self.push(Condition::new(face, Component::Absorbing(b as u8), TimeFunction::Constant(z)))?;
        }
        Ok(self)
    }

    /// The conditions, in the order they apply.
    pub fn conditions(&self) -> &[Condition<T>] {
        &self.conditions
    }

    /// Checks the conditions against a lattice of dimension `D`.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if a condition lies on an axis the lattice does not have or prescribes a
    /// component the dimension does not have.
    pub fn validate<const D: usize>(&self) -> Result<()> {
        for c in self.conditions.iter() {
            let local = matches!(
                c.component,
                Component::Surface | Component::SurfaceShear | Component::SurfaceSlip | Component::SurfaceVelocity(_) | Component::SurfaceAbsorbing(_)
            );
            if (c.face == Face::SURFACE && !local && !matches!(c.component, Component::Velocity(_))) || (c.face != Face::SURFACE && local) {
                return Err(Error::Invalid {
                    what: "the body's surface (Face::SURFACE) takes the surface components (and velocities), and only it does",
                });
            }
            if c.face.axis as usize >= D && c.face != Face::SURFACE {
                return Err(Error::Invalid {
                    what: "boundary face on an axis the lattice does not have",
                });
            }
            if c.component == Component::SurfaceSlip && !c.value.is_zero() {
                return Err(Error::Invalid {
                    what: "a surface slip condition takes no value (zero)",
                });
            }
            if let Component::SurfaceAbsorbing(_) = c.component {
                if !matches!(c.value, TimeFunction::Constant(z) if z > T::ZERO) {
                    return Err(Error::Invalid {
                        what: "an absorbing condition's value is its impedance, a positive constant",
                    });
                }
            }
            let ok = match c.component {
                Component::Velocity(k) | Component::Absorbing(k) => (k as usize) < D,
                Component::Stress(k) => (k as usize) < crate::state::stress_count(D),
                Component::Surface | Component::SurfaceSlip => D >= 2,
                Component::SurfaceShear => D == 2,
                Component::SurfaceVelocity(k) => D >= 2 && (k == 0 || (k == 1 && D == 2)),
                Component::SurfaceAbsorbing(k) => D >= 2 && k <= 1,
            };
            if !ok {
                return Err(Error::Invalid {
                    what: "boundary component the dimension does not have",
                });
            }
        }
        Ok(())
    }

    /// The conditions that act on real particle `i` of `lat`, one bit per condition (bit `k`:
    /// [`Boundary::conditions`]`[k]`); 0 for a particle no condition reaches.
    pub fn mask_of<const D: usize>(&self, lat: &Lattice<T, D>, i: usize) -> u32 {
        if lat.faces_of(i) == 0 && !lat.on_surface(i) {
            return 0;
        }
        let mut mask = 0u32;
        let mut covered = 0u8;
        for (k, c) in self.conditions.iter().enumerate() {
            if !c.fill && c.reaches(lat, i) {
                mask |= 1 << k;
                covered |= c.face.bit();
            }
        }
        for (k, c) in self.conditions.iter().enumerate() {
            if c.fill && covered & c.face.bit() == 0 && c.reaches(lat, i) {
                mask |= 1 << k;
            }
        }
        mask
    }

    /// The symmetry planes through real particle `i`, one bit per axis (bit `a`: the plane
    /// normal to axis `a`), for [`crate::operator::At::mirrored`]. Axis `a` counts when the
    /// particle lies on a face of axis `a` whose own conditions reaching it prescribe the normal
    /// velocity `v_a` and every shear stress `sigma_ab` (`b != a`) as zero at all times (a
    /// [`Boundary::symmetry`] face, or an equivalent set of entries), and no later condition on
    /// another face overrides one of those with anything but zero. A fixed face meeting
    /// a free one is not a symmetry plane at their edge: its zeros come from two faces.
    pub fn symmetry_planes<const D: usize>(&self, lat: &Lattice<T, D>, i: usize) -> u8 {
        let mask = self.mask_of(lat, i);
        if mask == 0 {
            return 0;
        }
        let acting = |k: usize| k < 32 && mask & (1u32 << k) != 0;
        let zero = |c: &Condition<T>| c.value.is_zero();
        // The effective prescription of a component at the particle: the last acting condition.
        let effective_zero = |comp: Component| {
            let mut last = None;
            for (k, c) in self.conditions.iter().enumerate() {
                if acting(k) && c.component == comp {
                    last = Some(zero(c));
                }
            }
            last == Some(true)
        };
        let mut planes = 0u8;
        for a in 0..D.min(3) {
            for face in [Face::low(a as u8), Face::high(a as u8)] {
                if !lat.on_face(i, face) {
                    continue;
                }
                let on_face = |comp: Component| {
                    self.conditions
                        .iter()
                        .enumerate()
                        .any(|(k, c)| acting(k) && c.face == face && c.component == comp && zero(c))
                };
                let mut comps = heapless::Vec::<Component, 3>::new();
                let _ = comps.push(Component::Velocity(a as u8));
                for b in (0..D.min(3)).filter(|&b| b != a) {
                    let _ = comps.push(Component::Stress(stress_index(a, b) as u8));
                }
                if comps.iter().all(|&c| on_face(c) && effective_zero(c)) {
                    planes |= 1u8 << a;
                }
            }
        }
        planes
    }

    /// Overwrites the prescribed components at time `t` in `fields` (indexed like the real
    /// particles of `lat`).
    #[inline]
    pub fn apply<const D: usize>(&self, lat: &Lattice<T, D>, t: T, fields: &mut [Fields<T>]) {
        if self.conditions.is_empty() {
            return;
        }
        let values = self.values(|f| f.at(t));
        for (i, f) in fields.iter_mut().enumerate() {
            self.apply_faces(self.mask_of(lat, i), &values, f, lat, i);
        }
    }

    /// [`Boundary::apply`] on particles stored packed (the workspace's real particles): the same
    /// values written on the same components.
    pub(crate) fn apply_packed<const D: usize>(&self, lat: &Lattice<T, D>, t: T, particles: &mut [crate::state::Packed<T, D>]) {
        if self.conditions.is_empty() {
            return;
        }
        let values = self.values(|f| f.at(t));
        for (i, p) in particles.iter_mut().enumerate() {
            let mut f = p.unpack();
            self.apply_faces(self.mask_of(lat, i), &values, &mut f, lat, i);
            *p = crate::state::Packed::pack(&f);
        }
    }

    /// The value of every condition (in order) from `value_of`, for [`Boundary::apply_faces`].
    pub(crate) fn values(&self, value_of: impl Fn(&TimeFunction<T>) -> T) -> [T; MAX_CONDITIONS] {
        let mut v = [T::ZERO; MAX_CONDITIONS];
        for (slot, c) in v.iter_mut().zip(self.conditions.iter()) {
            *slot = value_of(&c.value);
        }
        v
    }

    /// Applies the conditions of `mask` (from [`Boundary::mask_of`]) to one particle with
    /// `values` (from [`Boundary::values`]): the same result, particle by particle, as
    /// [`Boundary::apply`] over the whole set (conditions in order, a later one on the same
    /// component wins).
    ///
    /// `lat` and `i` name the particle: a stress on part of a face takes its share
    /// ([`Condition::share`]), a surface traction its normal ([`Lattice::surface_normal`]).
    #[inline(always)]
    pub(crate) fn apply_faces<const D: usize>(&self, mask: u32, values: &[T; MAX_CONDITIONS], f: &mut Fields<T>, lat: &Lattice<T, D>, i: usize) {
        if mask == 0 {
            return;
        }
        // The surface's outward normal, asked once; whether a surface traction was set on the
        // particle by an earlier condition (a later one on a part adds its share).
        let mut normal: Option<[T; 3]> = None;
        let mut set = false;
        for (k, (c, &value)) in self.conditions.iter().zip(values.iter()).enumerate() {
            if mask & (1u32 << (k as u32 & 31)) == 0 {
                continue;
            }
            match c.component {
                Component::Velocity(a) => {
                    if let Some(x) = f.v.get_mut(a as usize) {
                        *x = value;
                    }
                }
                Component::Stress(s) => {
                    if let Some(x) = f.s.get_mut(s as usize) {
                        *x = if c.is_partial() { value * c.share(lat, i) } else { value };
                    }
                }
                Component::Absorbing(b) => {
                    let a = c.face.axis as usize;
                    let n = if c.face.high { T::ONE } else { -T::ONE };
                    let si = stress_index(a, b as usize);
                    let (Some(&s), Some(&v)) = (f.s.get(si), f.v.get(b as usize)) else {
                        continue;
                    };
                    // Outgoing characteristic of the own state; the incoming one set to zero.
                    let w = n * s - value * v;
                    let half = T::of(0.5);
                    if let Some(x) = f.s.get_mut(si) {
                        *x = n * half * w;
                    }
                    if let Some(x) = f.v.get_mut(b as usize) {
                        *x = -half * w / value;
                    }
                }
                Component::Surface => {
                    let n = *normal.get_or_insert_with(|| lat.surface_normal(i));
                    if c.part == ALL_PARTS && !self.extrapolate {
                        surface_traction(&n, value, &mut f.s);
                    } else {
                        let share = c.surface_share(lat, i);
                        let mut v = value * share;
                        if !set {
                            surface_traction(&n, T::ZERO, &mut f.s);
                        }
                        if self.extrapolate {
                            v += share * extrapolation(lat, i, &n, value, &f.s);
                        }
                        add_outer(&n, &n, v, &mut f.s);
                    }
                    set = true;
                }
                Component::SurfaceShear => {
                    let n = *normal.get_or_insert_with(|| lat.surface_normal(i));
                    if !set {
                        surface_traction(&n, T::ZERO, &mut f.s);
                        set = true;
                    }
                    let v = value * c.surface_share(lat, i);
                    add_outer(&n, &tangent(&n), v + v, &mut f.s);
                }
                Component::SurfaceSlip => {
                    let n = *normal.get_or_insert_with(|| lat.surface_normal(i));
                    let tr = traction(&n, &f.s);
                    let tn = dot3(&tr, &n);
                    let tau = [tr[0] - tn * n[0], tr[1] - tn * n[1], tr[2] - tn * n[2]];
                    add_outer(&n, &tau, -(T::ONE + T::ONE), &mut f.s);
                }
                Component::SurfaceVelocity(a) => {
                    let n = *normal.get_or_insert_with(|| lat.surface_normal(i));
                    surface_velocity(&n, a, value, &mut f.v);
                }
                Component::SurfaceAbsorbing(b) => {
                    let n = *normal.get_or_insert_with(|| lat.surface_normal(i));
                    surface_absorbing(&n, b, value, f);
                }
            }
        }
    }
}

/// The normal stress that static equilibrium adds between a curved surface carrying the
/// normal traction `t` and real particle `i` off it: `delta (K : sigma - tr(K) t)`, `sigma` the
/// particle's stress with its traction removed (`P sigma P`, so that `K : sigma` takes its
/// tangential stresses; [`Boundary::extrapolate_surface`]).
fn extrapolation<T: Real, const D: usize>(lat: &Lattice<T, D>, i: usize, n: &[T; 3], t: T, s: &[T; 6]) -> T {
    let (delta, k) = lat.surface_offset(i);
    if delta == 0.0 {
        return T::ZERO;
    }
    let _ = n;
    let mut ks = 0.0;
    let mut tr = 0.0;
    for a in 0..3 {
        tr += k[a][a];
        for b in 0..3 {
            ks += k[a][b] * s.get(stress_index(a, b)).copied().unwrap_or(T::ZERO).f64();
        }
    }
    T::of(delta * (ks - tr * t.f64()))
}

/// `v . e = value` for `e` the outward normal `n` (`axis` 0) or the 2D tangent `s` (1), the
/// other components of `v` kept.
fn surface_velocity<T: Real>(n: &[T; 3], axis: u8, value: T, v: &mut [T; 3]) {
    let e = if axis == 0 { *n } else { tangent(n) };
    let d = value - dot3(v, &e);
    for (x, ek) in v.iter_mut().zip(e.iter()) {
        *x += d * *ek;
    }
}

/// The characteristic condition of the normal pair (`pair` 0) or the tangential pair (1) of a
/// surface of outward normal `n`, impedance `z` (see [`Component::SurfaceAbsorbing`]).
fn surface_absorbing<T: Real>(n: &[T; 3], pair: u8, z: T, f: &mut Fields<T>) {
    let half = T::of(0.5);
    let tr = traction(n, &f.s);
    let tn = dot3(&tr, n);
    let vn = dot3(&f.v, n);
    if pair == 0 {
        let w = tn - z * vn;
        add_outer(n, n, half * w - tn, &mut f.s);
        let dv = -half * w / z - vn;
        for (x, nk) in f.v.iter_mut().zip(n.iter()) {
            *x += dv * *nk;
        }
    } else {
        let mut dt = [T::ZERO; 3];
        for k in 0..3 {
            let tau = tr[k] - tn * n[k];
            let u = f.v[k] - vn * n[k];
            let w = tau - z * u;
            dt[k] = half * w - tau;
            f.v[k] += -half * w / z - u;
        }
        add_outer(n, &dt, T::ONE + T::ONE, &mut f.s);
    }
}
