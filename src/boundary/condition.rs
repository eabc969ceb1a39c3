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
    Surface,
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
    /// free faces).
    pub fill: bool,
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
            return lat.on_surface(i);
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
        }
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
    pub(crate) fn reapply_velocities<const D: usize>(&self, lat: &Lattice<T, D>, t: T, particles: &mut [crate::state::Packed<T, D>]) {
        if !self.conditions.iter().any(|c| matches!(c.component, Component::Velocity(_))) {
            return;
        }
        let values = self.values(|f| f.at(t));
        for (i, p) in particles.iter_mut().enumerate() {
            let mask = self.mask_of(lat, i);
            if mask == 0 {
                continue;
            }
            let mut f = p.unpack();
            let mut changed = false;
            for (k, (c, &value)) in self.conditions.iter().zip(values.iter()).enumerate() {
                if mask & (1u32 << (k as u32 & 31)) == 0 {
                    continue;
                }
                if let Component::Velocity(a) = c.component {
                    if let Some(x) = f.v.get_mut(a as usize) {
                        *x = value;
                        changed = true;
                    }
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
            if (c.face == Face::SURFACE) != (c.component == Component::Surface) {
                return Err(Error::Invalid {
                    what: "a surface traction acts on the body's surface (Face::SURFACE), and only it does",
                });
            }
            if c.face.axis as usize >= D && c.face != Face::SURFACE {
                return Err(Error::Invalid {
                    what: "boundary face on an axis the lattice does not have",
                });
            }
            let ok = match c.component {
                Component::Velocity(k) | Component::Absorbing(k) => (k as usize) < D,
                Component::Stress(k) => (k as usize) < crate::state::stress_count(D),
                Component::Surface => true,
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
                Component::Surface => surface_traction(&lat.surface_normal(i), value, &mut f.s),
            }
        }
    }
}
