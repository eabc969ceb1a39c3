//! Boundary conditions on real particles: prescribed velocity or stress components on the faces of
//! the lattice, with time functions (section 4).
//!
//! A condition overwrites one component on every real particle of one face, after every update of
//! the real particles (with its value at `t^{n+1}`) and on their own values at `t^{n+1/2}` used by
//! the difference gradient (docs/method.md, "Gradient in difference form"; with its mean over the step, see
//! [`TimeFunction::mean`]). Conditions apply in the order they were added, so where two
//! set the same component on a shared edge or corner, the last one wins.

use crate::error::{finite, Error, Result};
use crate::lattice::{Face, Lattice};
use crate::state::Fields;
use crate::Real;

/// Most conditions one problem may hold.
pub const MAX_CONDITIONS: usize = 24;

/// A prescribed value as a function of time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeFunction<T> {
    /// The same value at every time.
    Constant(T),
    /// `value` for `t < duration`, then 0: a step pulse, as the loading of section 4.
    ///
    /// At the instant of a jump the value after it is taken (right-continuous), at the start
    /// (`t = 0` gives `value`) as at the end (`t = duration` gives 0). The continuous problem does
    /// not care about one instant, but the scheme samples the boundary at `t^n` and `t^{n+1/2}`:
    /// with this convention both jumps are generated alike and a pulse of `duration = k dt` lasts
    /// exactly `k` steps. (Taking the paper's `t <= tf` literally switches the velocity off between
    /// `t^n` and `t^{n+1/2}` of one step, which measured a 17 % stress undershoot after the pulse
    /// on the paper's bar, against 5.7 % at the front.) The comparison is made with a relative
    /// tolerance of 1e-9, so that `t = n dt` computed in floating point falls on the side of the
    /// jump it is meant to.
    Pulse {
        /// Value during the pulse.
        value: T,
        /// End of the pulse \[s\].
        duration: T,
    },
}

impl<T: Real> TimeFunction<T> {
    /// Value at time `t` \[s\].
    #[inline]
    pub fn at(&self, t: T) -> T {
        match *self {
            TimeFunction::Constant(v) => v,
            TimeFunction::Pulse { value, duration } => {
                if t < duration * T::of(1.0 - 1e-9) {
                    value
                } else {
                    T::ZERO
                }
            }
        }
    }

    /// Value just before time `t` (the left limit: differs from [`TimeFunction::at`] only at a
    /// jump, such as a pulse's end).
    #[inline]
    pub fn before(&self, t: T) -> T {
        match *self {
            TimeFunction::Constant(v) => v,
            TimeFunction::Pulse { value, duration } => {
                if t <= duration * T::of(1.0 + 1e-9) {
                    value
                } else {
                    T::ZERO
                }
            }
        }
    }

    /// The half-step boundary datum of the limited scheme over `[t0, t1]`: the mean of the value
    /// just after `t0` and the value just before `t1`. It equals [`TimeFunction::mean`] for data
    /// constant over the step; a jump inside the step counts as half the step, as at its middle.
    /// (With the mean, a pulse ending inside a step leaves a blip of the opposite sign behind it:
    /// the face particle's stress is updated through the half-cell difference with a velocity
    /// already partly switched off while its own velocity at `t^n` still had the full value; the
    /// blip is a new extremum, which the limited scheme must not create.)
    #[inline]
    pub fn inner_mean(&self, t0: T, t1: T) -> T {
        T::of(0.5) * (self.at(t0) + self.before(t1))
    }

    /// Mean value over `[t0, t1]` (`t0 < t1`).
    ///
    /// The half step of the scheme uses the boundary data as the value at `t^{n+1/2}`, which
    /// stands for the whole step `[t^n, t^{n+1}]`: using the step's mean there instead of a point
    /// sample keeps a jump inside a step consistent with the values at `t^n` and `t^{n+1}`. For
    /// data that are constant over the step (every step of a pulse whose duration is a whole number
    /// of steps) the mean is the point value. A jump within 1e-9 (relative) of `t0` or `t1` is
    /// taken to be at it.
    #[inline]
    pub fn mean(&self, t0: T, t1: T) -> T {
        match *self {
            TimeFunction::Constant(v) => v,
            TimeFunction::Pulse { value, duration } => {
                let tol = T::of(1e-9) * duration;
                let mut d = duration;
                if (t1 - d).r_abs() <= tol {
                    d = t1;
                }
                if (t0 - d).r_abs() <= tol {
                    d = t0;
                }
                let on = (d.r_min(t1) - t0.r_max(T::ZERO)).r_max(T::ZERO);
                let len = t1 - t0;
                if len > T::ZERO {
                    value * on / len
                } else {
                    self.at(t0)
                }
            }
        }
    }

    fn validate(&self) -> Result<()> {
        match *self {
            TimeFunction::Constant(v) => finite("boundary value", v).map(|_| ()),
            TimeFunction::Pulse { value, duration } => {
                finite("loading.velocity", value)?;
                crate::error::non_negative("loading.duration", duration).map(|_| ())
            }
        }
    }
}

/// The component a condition prescribes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    /// Velocity along axis `k` [m/s].
    Velocity(u8),
    /// Stress component `k` in the layout `xx, yy, zz, xy, yz, zx` \[Pa\], tension positive.
    Stress(u8),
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

/// One prescribed component on one face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition<T> {
    /// The face whose real particles are constrained.
    pub face: Face,
    /// The prescribed component.
    pub component: Component,
    /// Its value in time.
    pub value: TimeFunction<T>,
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
        self.push(Condition {
            face,
            component: Component::Velocity(axis),
            value,
        })
    }

    /// Prescribes stress component `index` (layout `xx, yy, zz, xy, yz, zx`) on `face`.
    ///
    /// # Errors
    ///
    /// As [`Boundary::push`].
    pub fn stress(&mut self, face: Face, index: u8, value: TimeFunction<T>) -> Result<&mut Self> {
        self.push(Condition {
            face,
            component: Component::Stress(index),
            value,
        })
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
            if c.face.axis as usize >= D {
                return Err(Error::Invalid {
                    what: "boundary face on an axis the lattice does not have",
                });
            }
            let ok = match c.component {
                Component::Velocity(k) => (k as usize) < D,
                Component::Stress(k) => (k as usize) < crate::state::stress_count(D),
            };
            if !ok {
                return Err(Error::Invalid {
                    what: "boundary component the dimension does not have",
                });
            }
        }
        Ok(())
    }

    /// Overwrites the prescribed components at time `t` in `fields` (indexed like the real
    /// particles of `lat`).
    pub fn apply<const D: usize>(&self, lat: &Lattice<T, D>, t: T, fields: &mut [Fields<T>]) {
        self.apply_with(lat, fields, |f| f.at(t));
    }

    /// The value of every condition (in order) from `value_of`, for [`Boundary::apply_faces`].
    pub(crate) fn values(&self, value_of: impl Fn(&TimeFunction<T>) -> T) -> [T; MAX_CONDITIONS] {
        let mut v = [T::ZERO; MAX_CONDITIONS];
        for (slot, c) in v.iter_mut().zip(self.conditions.iter()) {
            *slot = value_of(&c.value);
        }
        v
    }

    /// Overwrites the prescribed components of one particle lying on the faces `faces` (a mask of
    /// [`Face::bit`]s) with `values` (from [`Boundary::values`]): the same result, particle by
    /// particle, as [`Boundary::apply`] over the whole set (conditions in order, a later one on
    /// the same component wins).
    #[inline]
    pub(crate) fn apply_faces(&self, faces: u8, values: &[T; MAX_CONDITIONS], f: &mut Fields<T>) {
        if faces == 0 {
            return;
        }
        for (c, &value) in self.conditions.iter().zip(values.iter()) {
            if faces & c.face.bit() == 0 {
                continue;
            }
            let slot = match c.component {
                Component::Velocity(a) => f.v.get_mut(a as usize),
                Component::Stress(s) => f.s.get_mut(s as usize),
            };
            if let Some(x) = slot {
                *x = value;
            }
        }
    }

    fn apply_with<const D: usize>(
        &self,
        lat: &Lattice<T, D>,
        fields: &mut [Fields<T>],
        value_of: impl Fn(&TimeFunction<T>) -> T,
    ) {
        for c in self.conditions.iter() {
            let value = value_of(&c.value);
            for k in 0..lat.face_len(c.face) {
                let Some(i) = lat.face_particle(c.face, k) else {
                    continue;
                };
                let Some(f) = fields.get_mut(i) else {
                    continue;
                };
                let slot = match c.component {
                    Component::Velocity(a) => f.v.get_mut(a as usize),
                    Component::Stress(s) => f.s.get_mut(s as usize),
                };
                if let Some(x) = slot {
                    *x = value;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected values from the definition: the pulse is 2 on [0, 1), 0 after.
    #[test]
    fn pulse_values_and_means() {
        let p = TimeFunction::Pulse { value: 2.0_f64, duration: 1.0 };
        assert_eq!(p.at(0.0), 2.0);
        assert_eq!(p.at(0.999), 2.0);
        assert_eq!(p.at(1.0), 0.0); // right-continuous
        assert_eq!(p.at(1.0 - 1e-12), 0.0); // round-off below the jump counts as at it
        assert_eq!(p.mean(0.2, 0.8), 2.0);
        assert_eq!(p.mean(0.5, 1.0 + 1e-13), 2.0); // step ending on the jump: fully on
        assert_eq!(p.mean(1.0 - 1e-13, 1.5), 0.0); // step starting on the jump: fully off
        assert!((p.mean(0.75, 1.25) - 1.0).abs() < 1e-15); // half on
        assert_eq!(TimeFunction::Constant(3.0_f64).mean(0.0, 5.0), 3.0);
    }

    /// Particle by particle (the fused step) and over the whole set (the definition) the boundary
    /// data give the same bits: every face and corner of a 2D lattice, with two conditions on the
    /// same component of a corner (the later one wins either way).
    #[test]
    fn per_particle_data_equal_the_whole_set() {
        let lat = Lattice::<f64, 2>::new([5, 4], [1.0, 0.5]).unwrap();
        let mut b = Boundary::new();
        b.symmetry(Face::low(0), 2).unwrap();
        b.traction_free(Face::high(0), 2).unwrap();
        b.velocity(Face::high(1), 1, TimeFunction::Pulse { value: -2.0, duration: 1.0 }).unwrap();
        b.stress(Face::low(1), 3, TimeFunction::Constant(7.0)).unwrap();
        b.velocity(Face::low(1), 0, TimeFunction::Constant(0.25)).unwrap();
        let n = lat.len(crate::Set::Real);
        let mut whole = [Fields::<f64>::ZERO; 20];
        for (i, f) in whole.iter_mut().enumerate() {
            f.s = [1.0 + i as f64, 2.0, 3.0, 4.0, 5.0, 6.0];
            f.v = [0.5 * i as f64, -1.0, 9.0];
        }
        let mut each = whole;
        b.apply(&lat, 0.5, &mut whole[..n]);
        let values = b.values(|f| f.at(0.5));
        for (i, f) in each.iter_mut().enumerate().take(n) {
            b.apply_faces(lat.faces_of(i), &values, f);
        }
        assert_eq!(whole, each);
        // And the data did act: the corner (0, 0) has the later xy condition, the last low-y one.
        assert_eq!(each[0].s[3], 7.0);
        assert_eq!(each[0].v[0], 0.25);
        assert_eq!(each[n - 1].v[1], -2.0);
    }
}
