//! The corrected SPH operators (eq. 24 and 28-30): the kernel ([`kernel`]), the weights of the
//! interpolation and the gradient ([`Stencil`], [`InterpolationOp`], [`GradientOp`]), and the
//! step's storage of them once per row class ([`rows`]).

pub mod kernel;
pub mod rows;
mod weights;

pub use weights::*;
