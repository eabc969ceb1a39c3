#![doc = include_str!("../README.md")]
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

#[cfg(feature = "std")]
extern crate std;

pub mod boundary;
pub mod error;
pub mod kernel;
pub mod lattice;
pub mod material;
pub mod operator;
pub mod probe;
mod real;
pub mod state;
pub mod taylor;

pub use boundary::{Boundary, Component, Condition, TimeFunction};
pub use error::{Error, Field, Result, Set};
pub use lattice::{Face, Lattice};
pub use material::{Material, Model, Perzyna};
pub use operator::{Gradient, Interpolation};
pub use probe::{Checksum, Probe};
pub use real::Real;
pub use state::Fields;
pub use taylor::{Kernel, Problem, Solver, StepReport, Workspace};
