#![doc = include_str!("../README.md")]
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
// Numerical loops index several arrays in lockstep over component ranges; iterator chains would
// hide the equations. Negated comparisons (`!(x > 0)`) are deliberate: they are true for NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

#[cfg(any(feature = "std", test))]
extern crate std;

pub mod boundary;
pub mod cases;
pub mod error;
pub mod exec;
pub mod fem;
pub mod kernel;
mod lanes;
pub mod lattice;
pub mod limiter;
pub mod material;
pub mod newmark;
pub mod operator;
pub mod probe;
mod real;
pub mod state;
pub mod taylor;

pub use boundary::{Boundary, Component, Condition, TimeFunction};
pub use error::{Error, Field, Result, Set};
pub use lattice::{Face, Lattice};
pub use limiter::Limiter;
pub use material::{Material, Model, Perzyna};
pub use newmark::{Newmark, NewmarkBar, NewmarkWorkspace};
pub use operator::{Gradient, Interpolation};
pub use probe::{Checksum, Probe};
pub use real::Real;
pub use state::Fields;
pub use fem::{Diagonal, Mass};
pub use exec::{Exec, Parts, Serial};
pub use taylor::{Energy, FemWorkspace, Kernel, Method, Problem, Solver, StepReport, Workspace};
