//! The body the particles fill: the structured [`Lattice`] of real particles with the virtual
//! particles at its cell centroids (Fig. 1 and 2), its [`Face`]s, volumes and neighbour search; the
//! same lattice as a finite-element mesh ([`mesh`]); the shapes of bodies other than the box
//! ([`shape`]: regions, their measures in a cell, their normals).

pub mod lattice;
pub mod mesh;
pub mod shape;

pub use lattice::{Face, Lattice};
