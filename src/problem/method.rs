//! The spatial method ([`Method`]) and its choices in one place ([`Method::choices`]): which
//! operators, which mass.

use crate::domain::mesh::Diagonal;

/// The spatial discretisation of the two Taylor steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Taylor-SPH: corrected SPH operators on the two particle sets (section 3.2), with the
    /// problem's [`Kernel`](super::Kernel).
    Tsph,
    /// Taylor-Galerkin FEM (section 3.3): linear elements on the lattice (1D segments, 2D
    /// triangles T3), one Gauss point per element in place of the virtual particles.
    TaylorGalerkin {
        /// Lumped or consistent mass (Jacobi iterations).
        mass: Mass,
        /// How each lattice cell is split into two triangles (2D).
        diagonal: Diagonal,
    },
}

/// Mass matrix of the Taylor-Galerkin step 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mass {
    /// Row-sum lumped mass: no solve.
    Lumped,
    /// Consistent mass, solved by Jacobi iterations.
    Consistent {
        /// Relative change below which the iteration stops.
        tolerance: f64,
        /// Most iterations per step; more is an error.
        max_iterations: u32,
    },
}

impl Method {
    /// What the method decides, in one place: every function that depends on the method asks
    /// this (the operators, the mass, and what follows from them).
    pub(crate) const fn choices(&self) -> Choices {
        match *self {
            Method::Tsph => Choices { elements: None, consistent: None },
            Method::TaylorGalerkin { mass, diagonal } => Choices {
                elements: Some(diagonal),
                consistent: match mass {
                    Mass::Lumped => None,
                    Mass::Consistent { tolerance, max_iterations } => Some((tolerance, max_iterations)),
                },
            },
        }
    }
}

/// A [`Method`]'s choices ([`Method::choices`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Choices {
    /// The operators: `None` for the corrected SPH operators on the two particle sets
    /// (TSPH, with the problem's [`Kernel`](super::Kernel)); `Some(diagonal)` for linear elements on
    /// the lattice, its cells split along `diagonal` in 2D, one Gauss point per element in place
    /// of the virtual particles (Taylor-Galerkin).
    pub(crate) elements: Option<Diagonal>,
    /// The consistent-mass solve after step 2 (Taylor-Galerkin with [`Mass::Consistent`]): its
    /// tolerance and iteration limit. `None`: lumped mass, no solve.
    pub(crate) consistent: Option<(f64, u32)>,
}
