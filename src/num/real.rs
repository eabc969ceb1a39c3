//! The scalar type: `f64` (the reference) or `f32` (what a Cortex-M4F runs in hardware).

use nalgebra::RealField;

/// A floating-point scalar the solver can run in.
///
/// Every transcendental the core uses goes through this trait and is implemented with [`libm`], so
/// that the same input gives the same bits on every target (docs/method.md, "Determinism"). The methods
/// are named with a `r_` prefix so they never clash with the inherent `f64` methods or with
/// [`RealField`]'s.
pub trait Real: RealField + Copy + PartialOrd + Default + core::fmt::Debug + Send + Sync + bytemuck::Zeroable {
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// Machine epsilon.
    const EPS: Self;
    /// Smallest positive normal value.
    const MIN_NORMAL: Self;
    /// Conversion from `f64` (rounding to nearest for `f32`).
    fn of(x: f64) -> Self;
    /// Conversion to `f64` (exact for both types).
    fn f64(self) -> f64;
    /// Square root (libm).
    fn r_sqrt(self) -> Self;
    /// `self^e` (libm).
    fn r_pow(self, e: Self) -> Self;
    /// Absolute value.
    fn r_abs(self) -> Self;
    /// `true` unless NaN or infinite.
    fn r_finite(self) -> bool;
    /// Largest integer value not above `self` (libm).
    fn r_floor(self) -> Self;
    /// The larger of two values (the first if either is NaN is not relied upon).
    #[inline]
    fn r_max(self, o: Self) -> Self {
        if o > self {
            o
        } else {
            self
        }
    }
    /// The smaller of two values.
    #[inline]
    fn r_min(self, o: Self) -> Self {
        if o < self {
            o
        } else {
            self
        }
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const EPS: Self = f64::EPSILON;
    const MIN_NORMAL: Self = f64::MIN_POSITIVE;
    #[inline]
    fn of(x: f64) -> Self {
        x
    }
    #[inline]
    fn f64(self) -> f64 {
        self
    }
    #[inline]
    fn r_sqrt(self) -> Self {
        libm::sqrt(self)
    }
    #[inline]
    fn r_pow(self, e: Self) -> Self {
        libm::pow(self, e)
    }
    #[inline]
    fn r_abs(self) -> Self {
        libm::fabs(self)
    }
    #[inline]
    fn r_finite(self) -> bool {
        self.is_finite()
    }
    #[inline]
    fn r_floor(self) -> Self {
        libm::floor(self)
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const EPS: Self = f32::EPSILON;
    const MIN_NORMAL: Self = f32::MIN_POSITIVE;
    #[inline]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn f64(self) -> f64 {
        self as f64
    }
    #[inline]
    fn r_sqrt(self) -> Self {
        libm::sqrtf(self)
    }
    #[inline]
    fn r_pow(self, e: Self) -> Self {
        libm::powf(self, e)
    }
    #[inline]
    fn r_abs(self) -> Self {
        libm::fabsf(self)
    }
    #[inline]
    fn r_finite(self) -> bool {
        self.is_finite()
    }
    #[inline]
    fn r_floor(self) -> Self {
        libm::floorf(self)
    }
}
