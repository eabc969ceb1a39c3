//! The body the particles fill: the structured [`Lattice`] of real particles with the virtual
//! particles at its cell centroids (Fig. 1 and 2), its [`Face`]s, volumes and neighbour search; the same lattice as a finite-element mesh
//! ([`mesh`]).

pub mod lattice;
pub mod mesh;

pub use lattice::{Face, Lattice};
