//! What the formulas shared by the scalar and the lane paths need of a number.

use crate::num::Real;
use core::ops::{Add, AddAssign, Div, Mul, Sub};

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
