//! The body the particles fill: the structured [`Lattice`] of real particles with the virtual
//! particles at its cell centroids (Fig. 1 and 2), its [`Face`]s, volumes and neighbour search.

pub mod lattice;

pub use lattice::{Face, Lattice};
