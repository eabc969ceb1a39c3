//! The paper's two baselines on the same storage model: Taylor-Galerkin FEM (section 3.3,
//! eq. 35-36; the operators and the consistent-mass solve) and Newmark's method for the 1D bar
//! (eq. 37, [`newmark`]).

mod galerkin;
pub mod newmark;

pub use galerkin::*;
