//! Numbers: the scalar type ([`Real`]) and the lanes, several target particles' values side by
//! side with element-wise arithmetic.

pub(crate) mod arith;
pub(crate) mod lanes;
mod real;

pub use real::Real;
