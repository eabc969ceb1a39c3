//! A run: the [`Solver`] over a [`crate::Workspace`], and the two Taylor steps it takes
//! ([`taylor`], eq. 31-34).

mod run;
pub mod taylor;

pub use run::*;
