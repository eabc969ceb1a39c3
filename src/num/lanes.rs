//! Several target particles at once: a value per lane, with element-wise arithmetic that the
//! compiler turns into vector instructions (SSE2 in the portable x86-64 build, AVX with
//! `-C target-cpu`). The fields of a lane group are in [`crate::state`], the formulas shared by
//! the scalar and the lane paths generic over [`Arith`].
//!
//! Every lane computes exactly the operations the scalar path computes for its target, in the
//! same order (the step's formulas are written once, generic over [`Arith`], and used by both
//! paths), and IEEE arithmetic is element-wise: the lane path gives the scalar path's bits.

use super::arith::Arith;
use crate::num::Real;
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
