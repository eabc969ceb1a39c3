//! Boundary conditions on real particles: prescribed velocity or stress components on the faces of
//! the lattice, or on part of a face, with time functions (section 4); and the characteristic
//! (absorbing) condition of a non-reflecting face.
//!
//! A condition overwrites one component on every real particle of its face (within its
//! [`Condition::range`]), after every update of the real particles (with its value at `t^{n+1}`)
//! and on their own values at `t^{n+1/2}` used by the difference gradient (with its mean over the
//! step, see [`TimeFunction::mean`]). Conditions apply in the order they were added, so where two
//! set the same component on a shared edge or corner, the last one wins.
//!
//! An absorbing condition ([`Component::Absorbing`]) does not overwrite a component with data: it
//! keeps the outgoing characteristic of the particle's own state and sets the incoming one to zero,
//! so that the traction and velocity satisfy `t_b = -Z v_b` (`Z = rho c_p` for the normal pair,
//! `rho c_s` for a shear pair). See [`Boundary::absorbing`].

use crate::error::{finite, positive, Error, Result};
use crate::lattice::{Face, Lattice};
use crate::state::Fields;
use crate::{Real, Set};

/// Most conditions one problem may hold (one bit each in a particle's condition mask).
pub const MAX_CONDITIONS: usize = 32;

/// Most points of a [`TimeFunction::Table`].
pub const TABLE_POINTS: usize = 16;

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
    /// tolerance ([`jump_tolerance`]: 1e-9 in `f64`, 64 units of roundoff, 7.6e-6, in `f32`),
    /// so that `t = n dt` computed in floating point falls on the side of the jump it is meant
    /// to.
    Pulse {
        /// Value during the pulse.
        value: T,
        /// End of the pulse \[s\].
        duration: T,
    },
    /// `value * min(t / rise, 1)` for `t >= 0`: a linear rise to `value` over `rise`, then held.
    Ramp {
        /// Value reached at `t = rise` and held after.
        value: T,
        /// Rise time \[s\], positive.
        rise: T,
    },
    /// Piecewise linear through `(t[k], value[k])`, `k < len`; the first value before `t[0]`,
    /// the last one after `t[len - 1]`.
    Table {
        /// Points in use (1 to [`TABLE_POINTS`]).
        len: u8,
        /// Times \[s\], strictly increasing.
        t: [T; TABLE_POINTS],
        /// Values at those times.
        value: [T; TABLE_POINTS],
    },
    /// Ricker wavelet `amplitude (1 - 2 a) exp(-a)`, `a = (pi frequency (t - delay))^2`: peak
    /// `amplitude` at `t = delay`, peak frequency `frequency` of its spectrum.
    Ricker {
        /// Value at the peak.
        amplitude: T,
        /// Peak frequency \[Hz\], positive.
        frequency: T,
        /// Time of the peak \[s\].
        delay: T,
    },
    /// `amplitude sin(2 pi frequency t)` for `0 <= t < cycles / frequency`, then 0.
    Sine {
        /// Amplitude.
        amplitude: T,
        /// Frequency \[Hz\], positive.
        frequency: T,
        /// Number of periods, positive (need not be whole).
        cycles: T,
    },
}

/// Relative tolerance within which a time lies on a pulse's jump: `max(1e-9, 64 eps)` of the
/// scalar type (1e-9 in `f64`; 7.6e-6 in `f32`, where `t = n dt` rounds by several 1e-8 of `t`
/// and `1 - 1e-9` would round to 1). A pulse of `duration = k dt` then lasts exactly `k` steps in
/// both precisions: in `f32` with 1e-9 the limited scheme's boundary datum put the end of the
/// 2 ms pulse of `plane_wave_2d` half a step late (6.6 % of the peak at the pulse's tail).
pub fn jump_tolerance<T: Real>() -> T {
    let eps = T::of(64.0) * T::EPS;
    let floor = T::of(1e-9);
    if eps > floor {
        eps
    } else {
        floor
    }
}

/// The amplitude and frequency of a wave shape (`ricker`, `sine`): finite, and positive.
fn wave<T: Real>(amplitude: T, frequency: T) -> Result<()> {
    finite("time.value", amplitude)?;
    positive("time.frequency", frequency).map(|_| ())
}

impl<T: Real> TimeFunction<T> {
    /// `true` if the function is zero at every time (a zero constant, or a zero value or
    /// amplitude of any shape).
    pub fn is_zero(&self) -> bool {
        match *self {
            TimeFunction::Constant(v)
            | TimeFunction::Pulse { value: v, .. }
            | TimeFunction::Ramp { value: v, .. }
            | TimeFunction::Ricker { amplitude: v, .. }
            | TimeFunction::Sine { amplitude: v, .. } => v == T::ZERO,
            TimeFunction::Table { len, value, .. } => value.iter().take(len as usize).all(|&v| v == T::ZERO),
        }
    }

    /// Value at time `t` \[s\].
    #[inline]
    pub fn at(&self, t: T) -> T {
        match *self {
            TimeFunction::Constant(v) => v,
            TimeFunction::Pulse { value, duration } => {
                if t < duration * (T::ONE - jump_tolerance::<T>()) {
                    value
                } else {
                    T::ZERO
                }
            }
            _ => T::of(self.value_f64(t.f64())),
        }
    }

    /// The value of the shapes other than `Constant` and `Pulse`, in f64 (libm).
    // `max(..).min(..)` rather than `clamp`: clamp asserts its bounds, a panicking branch.
    #[allow(clippy::manual_clamp)]
    fn value_f64(&self, t: f64) -> f64 {
        use core::f64::consts::PI;
        match *self {
            TimeFunction::Constant(v) => v.f64(),
            TimeFunction::Pulse { .. } => self.at(T::of(t)).f64(),
            TimeFunction::Ramp { value, rise } => {
                let r = rise.f64();
                let x = if r > 0.0 { (t / r).max(0.0).min(1.0) } else { 1.0 };
                value.f64() * x
            }
            TimeFunction::Table { len, t: ts, value } => {
                let n = (len as usize).min(TABLE_POINTS);
                let (Some(first), Some(last)) = (ts.first(), ts.get(n.wrapping_sub(1))) else {
                    return 0.0;
                };
                if n == 0 {
                    return 0.0;
                }
                if t <= first.f64() {
                    return value.first().map_or(0.0, |v| v.f64());
                }
                if t >= last.f64() {
                    return value.get(n - 1).map_or(0.0, |v| v.f64());
                }
                for k in 1..n {
                    let (Some(&t0), Some(&t1), Some(&v0), Some(&v1)) =
                        (ts.get(k - 1), ts.get(k), value.get(k - 1), value.get(k))
                    else {
                        break;
                    };
                    let (t0, t1) = (t0.f64(), t1.f64());
                    if t < t1 && t1 > t0 {
                        let a = (t - t0) / (t1 - t0);
                        return v0.f64() + a * (v1.f64() - v0.f64());
                    }
                }
                0.0
            }
            TimeFunction::Ricker { amplitude, frequency, delay } => {
                let x = PI * frequency.f64() * (t - delay.f64());
                let a = x * x;
                amplitude.f64() * (1.0 - 2.0 * a) * libm::exp(-a)
            }
            TimeFunction::Sine { amplitude, frequency, cycles } => {
                let f = frequency.f64();
                if t >= 0.0 && f > 0.0 && t < cycles.f64() / f {
                    amplitude.f64() * libm::sin(2.0 * PI * f * t)
                } else {
                    0.0
                }
            }
        }
    }

    /// An antiderivative `F` of the value (`F' = f` for `t >= 0`), in f64, for the means of the
    /// shapes other than `Constant` and `Pulse` and for Newmark's displacement loading.
    #[allow(clippy::manual_clamp)]
    pub(crate) fn antiderivative(&self, t: f64) -> f64 {
        use core::f64::consts::PI;
        match *self {
            TimeFunction::Constant(v) => v.f64() * t,
            TimeFunction::Pulse { value, duration } => {
                let d = duration.f64();
                value.f64() * t.max(0.0).min(d.max(0.0))
            }
            TimeFunction::Ramp { value, rise } => {
                let (v, r) = (value.f64(), rise.f64());
                if t <= 0.0 {
                    0.0
                } else if r <= 0.0 {
                    v * t
                } else if t <= r {
                    v * t * t / (2.0 * r)
                } else {
                    v * (0.5 * r + (t - r))
                }
            }
            TimeFunction::Table { len, t: ts, value } => {
                // Integral from t[0], exact for the piecewise linear function.
                let n = (len as usize).min(TABLE_POINTS);
                let (Some(t0), Some(v0)) = (ts.first(), value.first()) else {
                    return 0.0;
                };
                if n == 0 {
                    return 0.0;
                }
                let (t0, v0) = (t0.f64(), v0.f64());
                if t <= t0 {
                    return v0 * (t - t0);
                }
                let mut sum = 0.0;
                for k in 1..n {
                    let (Some(&a), Some(&b), Some(&va), Some(&vb)) =
                        (ts.get(k - 1), ts.get(k), value.get(k - 1), value.get(k))
                    else {
                        break;
                    };
                    let (a, b, va, vb) = (a.f64(), b.f64(), va.f64(), vb.f64());
                    if t <= b {
                        let len = t - a;
                        let vt = if b > a { va + (vb - va) * len / (b - a) } else { va };
                        return sum + 0.5 * (va + vt) * len;
                    }
                    sum += 0.5 * (va + vb) * (b - a);
                }
                let (Some(tl), Some(vl)) = (ts.get(n - 1), value.get(n - 1)) else {
                    return sum;
                };
                sum + vl.f64() * (t - tl.f64())
            }
            TimeFunction::Ricker { amplitude, frequency, delay } => {
                // d/dtau [tau exp(-(pi f tau)^2)] = (1 - 2 (pi f tau)^2) exp(-(pi f tau)^2).
                let tau = t - delay.f64();
                let x = PI * frequency.f64() * tau;
                amplitude.f64() * tau * libm::exp(-x * x)
            }
            TimeFunction::Sine { amplitude, frequency, cycles } => {
                let f = frequency.f64();
                if f <= 0.0 {
                    return 0.0;
                }
                let te = t.max(0.0).min((cycles.f64() / f).max(0.0));
                amplitude.f64() * (1.0 - libm::cos(2.0 * PI * f * te)) / (2.0 * PI * f)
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
                if t <= duration * (T::ONE + jump_tolerance::<T>()) {
                    value
                } else {
                    T::ZERO
                }
            }
            // The other shapes are continuous.
            _ => self.at(t),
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
    /// of steps) the mean is the point value. A jump within [`jump_tolerance`] (relative) of `t0`
    /// or `t1` is taken to be at it. The smooth shapes use their exact integral over the step.
    #[inline]
    pub fn mean(&self, t0: T, t1: T) -> T {
        match *self {
            TimeFunction::Constant(v) => v,
            TimeFunction::Pulse { value, duration } => {
                let tol = jump_tolerance::<T>() * duration;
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
            _ => {
                let (a, b) = (t0.f64(), t1.f64());
                if b > a {
                    T::of((self.antiderivative(b) - self.antiderivative(a)) / (b - a))
                } else {
                    self.at(t0)
                }
            }
        }
    }

    /// Checks the parameters; the error names the bad one.
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the first bad parameter (a value that
    /// is not finite, a non-positive duration, rise, frequency or cycle count, a table whose times
    /// do not increase).
    pub fn validate(&self) -> Result<()> {
        match *self {
            TimeFunction::Constant(v) => finite("boundary value", v).map(|_| ()),
            TimeFunction::Pulse { value, duration } => {
                finite("loading.velocity", value)?;
                crate::error::non_negative("loading.duration", duration).map(|_| ())
            }
            TimeFunction::Ramp { value, rise } => {
                finite("time.value", value)?;
                positive("time.rise", rise).map(|_| ())
            }
            TimeFunction::Table { len, t, value } => {
                let n = len as usize;
                if n == 0 || n > TABLE_POINTS {
                    return Err(Error::OutOfRange {
                        name: "time.t",
                        requirement: "1 to 16 points",
                    });
                }
                for k in 0..n {
                    let (Some(&tk), Some(&vk)) = (t.get(k), value.get(k)) else {
                        break;
                    };
                    finite("time.t", tk)?;
                    finite("time.value", vk)?;
                    if k > 0 && !t.get(k - 1).is_some_and(|&p| tk > p) {
                        return Err(Error::OutOfRange {
                            name: "time.t",
                            requirement: "strictly increasing",
                        });
                    }
                }
                Ok(())
            }
            TimeFunction::Ricker { amplitude, frequency, delay } => {
                wave(amplitude, frequency)?;
                finite("time.delay", delay).map(|_| ())
            }
            TimeFunction::Sine { amplitude, frequency, cycles } => {
                wave(amplitude, frequency)?;
                positive("time.cycles", cycles).map(|_| ())
            }
        }
    }

    /// The same shape with every value multiplied by `k` (the amplitude of a unit shape).
    pub fn scaled(&self, k: T) -> Self {
        match *self {
            TimeFunction::Constant(v) => TimeFunction::Constant(v * k),
            TimeFunction::Pulse { value, duration } => TimeFunction::Pulse {
                value: value * k,
                duration,
            },
            TimeFunction::Ramp { value, rise } => TimeFunction::Ramp { value: value * k, rise },
            TimeFunction::Table { len, t, value } => TimeFunction::Table {
                len,
                t,
                value: value.map(|v| v * k),
            },
            TimeFunction::Ricker { amplitude, frequency, delay } => TimeFunction::Ricker {
                amplitude: amplitude * k,
                frequency,
                delay,
            },
            TimeFunction::Sine { amplitude, frequency, cycles } => TimeFunction::Sine {
                amplitude: amplitude * k,
                frequency,
                cycles,
            },
        }
    }
}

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
        let x = lat.position(Set::Real, i);
        let h = lat.spacing();
        let n = lat.counts();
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
            let (c, w) = (x[j].f64(), 0.5 * h[j].f64());
            let top = n[j].saturating_sub(1) as f64 * h[j].f64();
            let (l, r) = ((c - w).max(0.0), (c + w).min(top));
            if r <= l {
                return T::ZERO;
            }
            share *= ((r.min(hi.f64()) - l.max(lo.f64())).max(0.0) / (r - l)).min(1.0);
        }
        // Rounded to a multiple of 2^-40, so that a cell the range covers up to the rounding of
        // its ends gets exactly 1 (and half a cell exactly 1/2).
        let q = 1_099_511_627_776.0;
        T::of(libm::round(share * q) / q)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A pulse of `duration = k dt` lasts exactly `k` steps when `t = n dt` is computed in the
    /// scalar type, in `f32` as in `f64` (the convention of [`TimeFunction::Pulse`]): `at` is the
    /// value for `n < k`, `before` for `n <= k`, and the limited scheme's half-step datum is the
    /// whole value for the steps `n < k`, zero after. Expected: the definition of the pulse.
    #[test]
    fn a_pulse_of_whole_steps_lasts_them_in_both_precisions() {
        fn check<T: Real>(dt: f64, k: u32) {
            let dt_t = T::of(dt);
            let f = TimeFunction::Pulse { value: T::ONE, duration: T::of(k as f64 * dt) };
            for n in 0..(2 * k) {
                let (t0, t1) = (T::of(n as f64) * dt_t, T::of((n + 1) as f64) * dt_t);
                assert_eq!(f.at(t0) == T::ONE, n < k, "at, step {n} of {k}, dt {dt}");
                assert_eq!(f.before(t0) == T::ONE, n <= k, "before, step {n} of {k}, dt {dt}");
                let m = f.inner_mean(t0, t1);
                assert_eq!(m.f64(), if n < k { 1.0 } else { 0.0 }, "inner mean, step {n} of {k}, dt {dt}");
            }
        }
        for (dt, k) in [(4e-5, 50), (5e-5, 20), (1e-4, 30), (2.5e-5, 160), (3.3e-5, 77)] {
            check::<f64>(dt, k);
            check::<f32>(dt, k);
        }
    }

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
            b.apply_faces(b.mask_of(&lat, i), &values, f, &lat, i);
        }
        assert_eq!(whole, each);
        // And the data did act: the corner (0, 0) has the later xy condition, the last low-y one.
        assert_eq!(each[0].s[3], 7.0);
        assert_eq!(each[0].v[0], 0.25);
        assert_eq!(each[n - 1].v[1], -2.0);
    }

    /// Expected: each shape's definition at chosen points, and its step mean equal to a fine
    /// midpoint-rule integral of the point values (the mean is the exact integral over the step;
    /// the midpoint rule is within 1e-4 here, the pulse's jump included).
    #[test]
    fn shapes_values_and_means() {
        let mut t = [0.0; TABLE_POINTS];
        let mut v = [0.0; TABLE_POINTS];
        t[..3].copy_from_slice(&[1.0, 2.0, 4.0]);
        v[..3].copy_from_slice(&[0.0, 2.0, -2.0]);
        let table = TimeFunction::Table { len: 3, t, value: v };
        assert_eq!(table.at(0.5), 0.0);
        assert_eq!(table.at(1.5), 1.0);
        assert_eq!(table.at(3.0), 0.0);
        assert_eq!(table.at(9.0), -2.0);
        let ramp = TimeFunction::Ramp { value: 4.0, rise: 2.0 };
        assert_eq!(ramp.at(1.0), 2.0);
        assert_eq!(ramp.at(3.0), 4.0);
        let ricker = TimeFunction::Ricker { amplitude: 3.0_f64, frequency: 10.0, delay: 0.1 };
        assert!((ricker.at(0.1) - 3.0).abs() < 1e-15);
        // Zeros of (1 - 2 a): a = 1/2, tau = 1 / (pi f sqrt 2).
        let tz = 0.1 + 1.0 / (core::f64::consts::PI * 10.0 * 2f64.sqrt());
        assert!(ricker.at(tz).abs() < 1e-12);
        let sine = TimeFunction::Sine { amplitude: 2.0_f64, frequency: 5.0, cycles: 1.5 };
        assert!((sine.at(0.05) - 2.0).abs() < 1e-12);
        assert_eq!(sine.at(0.31), 0.0);
        for f in [table, ramp, ricker, sine, TimeFunction::Pulse { value: 2.0, duration: 0.25 }] {
            for &(a, b) in &[(0.0, 0.3), (0.7, 1.9), (1.2, 3.3), (0.05, 0.12), (3.9, 4.6)] {
                let n = 20000;
                let h = (b - a) / n as f64;
                let num: f64 = (0..n).map(|k| f.at(a + (k as f64 + 0.5) * h)).sum::<f64>() / n as f64;
                assert!((f.mean(a, b) - num).abs() < 1e-4, "{f:?} on [{a}, {b}]: {} vs {num}", f.mean(a, b));
            }
        }
        assert!(TimeFunction::Ricker { amplitude: 1.0, frequency: 0.0, delay: 0.0 }.validate().is_err());
        let mut bad = t;
        bad[2] = 1.5;
        assert!(TimeFunction::Table { len: 3, t: bad, value: v }.validate().is_err());
    }

    /// Expected: a condition with a range reaches exactly the face particles inside it (ends
    /// included), and a fill condition only the face particles no other condition of its face
    /// reaches.
    #[test]
    fn ranges_and_fill() {
        let lat = Lattice::<f64, 2>::new([5, 3], [1.0, 0.5]).unwrap();
        let mut b = Boundary::new();
        let mut fill = Condition::new(Face::high(1), Component::Stress(1), TimeFunction::Constant(0.0));
        fill.fill = true;
        b.push(fill).unwrap();
        let mut load = Condition::new(Face::high(1), Component::Stress(1), TimeFunction::Constant(-1.0));
        load.range[0] = [0.0, 0.5];
        b.push(load).unwrap();
        // Top row: particles 10..15 at x = 0, 0.25, 0.5, 0.75, 1.
        let masks: heapless::Vec<u32, 5> = (10..15).map(|i| b.mask_of(&lat, i)).collect();
        assert_eq!(&masks[..], &[2, 2, 2, 1, 1]);
        assert_eq!(b.mask_of(&lat, 7), 0);
        let mut bad = Condition::new(Face::high(1), Component::Stress(1), TimeFunction::Constant(0.0));
        bad.range[0] = [0.6, 0.2];
        assert!(b.push(bad).is_err());
    }

    /// Expected: the absorbing projection keeps the outgoing characteristic `t - Z v` and makes
    /// the incoming one `t + Z v` zero; a state that is already a pure outgoing wave is unchanged.
    #[test]
    fn absorbing_projection() {
        let lat = Lattice::<f64, 1>::new([3], [1.0]).unwrap();
        let m = crate::Material { density: 2.0, young: 8.0, poisson: 0.0, model: crate::Model::Elastic };
        let z = 2.0 * 2.0; // rho c, c = sqrt(8 / 2) = 2
        let mut b = Boundary::new();
        b.absorbing(Face::high(0), 1, &m).unwrap();
        b.absorbing(Face::low(0), 1, &m).unwrap();
        let mut f = [Fields::<f64>::ZERO; 3];
        // Right end: a right-going wave has sigma = -Z v: unchanged.
        f[2].v[0] = 0.5;
        f[2].s[0] = -z * 0.5;
        // Left end: any state; afterwards sigma = +Z v (left-going), t - Z v kept (t = -sigma).
        f[0].v[0] = 0.3;
        f[0].s[0] = 0.7;
        let w = -0.7 - z * 0.3;
        b.apply(&lat, 0.0, &mut f);
        assert_eq!(f[2].v[0], 0.5);
        assert_eq!(f[2].s[0], -z * 0.5);
        assert!((f[0].s[0] - z * f[0].v[0]).abs() < 1e-15);
        assert!((-f[0].s[0] - z * f[0].v[0] - w).abs() < 1e-15);
    }
}
