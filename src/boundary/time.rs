//! Time functions: a prescribed value as a function of time ([`TimeFunction`]: constants, pulses,
//! ramps, tables, wave shapes), its value at an instant, its mean over a step and the
//! tolerance within which a time lies on a jump.

use crate::error::{finite, positive, Error, Result};
use crate::Real;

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
