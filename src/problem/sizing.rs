//! Capacities before building: what a [`Problem`] needs of a [`Workspace`](crate::Workspace), and how many bytes a
//! workspace of given capacities takes.
//!
//! A workspace `Workspace<T, D, N, E>` fits a problem when `N` is at least the larger of its real
//! and virtual particle counts and `E` at least the largest of its four operators' class entries
//! (the operators are stored once per row class, [`crate::operator::rows`]; for Taylor-Galerkin the
//! neighbour pairs, and the consistent mass matrix's entries). Its fifth parameter, the
//! limiter's capacity `L` (default `N`), must be at least the virtual particle count when the
//! problem uses a limiter; `L = 0` is a workspace for the paper's scheme only. [`Problem::requirements`] computes these numbers exactly, by running the
//! operators' neighbour search and weight computation without storing anything (so it costs
//! about as much as [`crate::Solver::new`]'s setup); [`workspace_bytes`] and
//! [`workspace_bytes_with`] give the size of the workspace that results, as `const fn`s.
//!
//! # Examples
//!
//! ```
//! use tsph::{cases, workspace_bytes, Kernel, Material, Model, Workspace};
//!
//! let m = Material::<f64> { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic };
//! let bar = cases::bar(1.0, 251, m, 1.0, 2.5e-3, 1.5e-5, Kernel::default())?;
//! let need = bar.requirements()?;
//! assert_eq!((need.real, need.virtual_particles), (251, 250));
//! // Neighbour pairs per operator; the row classes' entries (what the workspace stores).
//! assert_eq!(need.operator_entries, [500, 500, 502, 500]);
//! assert_eq!(need.class_entries, [6, 6, 6, 4]);
//! assert_eq!((need.particles, need.entries), (251, 6));
//! assert!(need.fits::<251, 6>() && !need.fits::<251, 5>());
//! // The paper's scheme reads no limiter storage: a workspace with `L = 0` holds it.
//! assert_eq!(need.limiter_particles, 0);
//! assert!(need.fits_with::<251, 6, 0>());
//! // The bytes of a workspace sized exactly for it, and of the default one (`L = N`):
//! assert_eq!(need.workspace_bytes::<f64, 1>(), core::mem::size_of::<Workspace<f64, 1, 251, 6, 0>>());
//! assert_eq!(need.workspace_bytes::<f64, 1>(), 40_600); // 251 * 17 bytes less, and the rounding
//! assert_eq!(workspace_bytes::<f64, 1>(251, 6), 44_864);
//! assert_eq!(workspace_bytes::<f64, 1>(251, 6), core::mem::size_of::<Workspace<f64, 1, 251, 6>>());
//!
//! // With the limiter the workspace also holds one limiter slot per virtual particle.
//! let mut limited = bar;
//! limited.limiter = tsph::Limiter::MONOTONE;
//! let need = limited.requirements()?;
//! assert_eq!(need.limiter_particles, 250);
//! assert!(need.fits::<251, 6>() && need.fits_with::<251, 6, 250>() && !need.fits_with::<251, 6, 0>());
//! assert_eq!(need.workspace_bytes::<f64, 1>(), core::mem::size_of::<Workspace<f64, 1, 251, 6, 250>>());
//! # Ok::<(), tsph::Error>(())
//! ```

use core::mem::size_of;

use crate::error::{Result, Set};
use crate::limiter::Limiter;
use crate::operator::rows::{GradRows, InterpRows};
use crate::state::{Fields, Packed, PackedSource};
use crate::domain::mesh;
use crate::problem::{Choices, Problem};
use crate::Real;

/// What a problem needs of a workspace, counted exactly ([`Problem::requirements`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Requirements {
    /// Real particles (the lattice nodes).
    pub real: usize,
    /// Virtual particles (the cell centroids) for TSPH; elements (one Gauss point each) for
    /// Taylor-Galerkin.
    pub virtual_particles: usize,
    /// The smallest capacity `N`: the larger of `real` and `virtual_particles`.
    pub particles: usize,
    /// Entries (neighbour pairs) of the four operators, in the order of
    /// [`crate::Solver::operator_entries`]: real-to-virtual interpolation and gradient,
    /// virtual-to-real interpolation and gradient.
    pub operator_entries: [usize; 4],
    /// The capacity each operator's row classes ([`crate::operator::rows`]) need: their entries, and at
    /// least their number (TSPH: exact; Taylor-Galerkin: the pairs, an upper bound).
    pub class_entries: [usize; 4],
    /// Entries of the consistent mass matrix (Taylor-Galerkin with a consistent mass; else 0).
    pub mass_entries: usize,
    /// The smallest capacity `E`: the largest of `class_entries` and `mass_entries`.
    pub entries: usize,
    /// The smallest limiter capacity `L` (the fifth parameter of [`Workspace`](crate::Workspace)):
    /// `virtual_particles` when the problem's limiter is on, else 0.
    pub limiter_particles: usize,
}

impl Requirements {
    /// True if a `Workspace<_, _, N, E>` with the default limiter capacity `L = N` (and, for a
    /// consistent mass, a `FemWorkspace<_, N, E>`) holds the problem. Such a workspace holds
    /// the limiter of every problem that fits its `N`.
    pub const fn fits<const N: usize, const E: usize>(&self) -> bool {
        self.particles <= N && self.entries <= E
    }

    /// True if a `Workspace<_, _, N, E, L>` (and, for a consistent mass, a
    /// `FemWorkspace<_, N, E>`) holds the problem: [`Requirements::fits`] and
    /// `limiter_particles <= L`.
    pub const fn fits_with<const N: usize, const E: usize, const L: usize>(&self) -> bool {
        self.fits::<N, E>() && self.limiter_particles <= L
    }

    /// Bytes of the workspace sized exactly for the problem, `Workspace<T, D, N, E, L>` with
    /// `N = particles`, `E = entries` and `L = limiter_particles` ([`workspace_bytes_with`]):
    /// for the paper's scheme (no limiter) a workspace with `L = 0`, `2 D D size_of::<T>() +
    /// 1` bytes per particle less than the default `L = N` ([`workspace_bytes`]). This is what
    /// [`crate::Solver::used_bytes`] reports for the run.
    pub const fn workspace_bytes<T: Real, const D: usize>(&self) -> usize {
        workspace_bytes_with::<T, D>(self.particles, self.entries, self.limiter_particles)
    }

    /// Bytes of the `FemWorkspace<T, N, E>` sized exactly for the problem:
    /// [`fem_workspace_bytes`]. Needed only for a consistent mass.
    pub const fn fem_workspace_bytes<T: Real>(&self) -> usize {
        fem_workspace_bytes::<T>(self.particles, self.entries)
    }
}

impl<T: Real, const D: usize> Problem<T, D> {
    /// The exact capacities the problem needs: particles per set and entries per operator, as
    /// [`crate::Solver::new`] would store them, computed without a workspace (the weights are
    /// computed and dropped, so this takes about as long as the solver's setup).
    ///
    /// # Errors
    ///
    /// [`Problem::validate`]'s errors; [`crate::Error::IllConditioned`] if a correction matrix
    /// stays singular with the largest support; [`crate::Error::Capacity`] if one particle has more than
    /// [`crate::operator::MAX_LOCAL`] neighbours (a support far wider than the default).
    pub fn requirements(&self) -> Result<Requirements> {
        self.validate()?;
        let lat = &self.lattice;
        let real = lat.len(Set::Real);
        let (virtual_particles, operator_entries, class_entries, mass_entries) = match self.method.choices() {
            Choices { elements: None, .. } => {
                let (h0, k) = (self.h0(), self.kernel);
                let ops = [
                    InterpRows::<T, 0, 0>::counts_for_mirrored(lat, Set::Real, Set::Virtual, h0, k.interpolation, k.shape, |_| 0)?,
                    GradRows::<T, D, 0, 0>::counts_for_mirrored(lat, Set::Real, Set::Virtual, h0, k.gradient, k.shape, |_| 0)?,
                    InterpRows::<T, 0, 0>::counts_for_mirrored(lat, Set::Virtual, Set::Real, h0, k.interpolation, k.shape, |i| {
                        self.symmetry_planes(i)
                    })?,
                    GradRows::<T, D, 0, 0>::counts_for_mirrored(lat, Set::Virtual, Set::Real, h0, k.gradient, k.shape, |i| {
                        self.symmetry_planes(i)
                    })?,
                ];
                (lat.len(Set::Virtual), ops.map(|o| o.0), ops.map(|o| o.1), 0)
            }
            Choices { elements: Some(diagonal), consistent } => {
                let e = mesh::operator_entries(lat);
                let m = if consistent.is_some() { mesh::mass_entries(lat, diagonal)? } else { 0 };
                // The element operators' classes are not counted ahead: their pairs bound them.
                (mesh::element_count(lat), [e; 4], [e; 4], m)
            }
        };
        let mut entries = mass_entries;
        for e in class_entries {
            entries = entries.max(e);
        }
        Ok(Requirements {
            real,
            virtual_particles,
            particles: real.max(virtual_particles),
            operator_entries,
            class_entries,
            mass_entries,
            entries,
            limiter_particles: if self.limiter == Limiter::None { 0 } else { virtual_particles },
        })
    }
}

/// `x` rounded up to a multiple of `a` (a power of two).
const fn round_up(x: usize, a: usize) -> usize {
    (x + a - 1) & !(a - 1)
}

/// Bytes of one operator's compressed row list with weights of `w` bytes: two counters, `n`
/// row ends and `e` neighbour indices (`u32`), `e` weights.
const fn stencil_bytes(n: usize, e: usize, w: usize) -> usize {
    round_up(2 * size_of::<usize>() + 4 * n + 4 * e + w * e, align_of_stencil())
}

/// Bytes of one operator stored as row classes ([`crate::operator::rows::Rows`]) with weights of `w` bytes
/// and own weights of `o` bytes: five counters, a `u32` and two flags, a zero own weight, per
/// target its class and base (`u32`), per entry slot a class end (`u32`) and own weight (room for
/// as many classes as entries), an offset (`u32`) and a weight.
const fn rows_bytes(n: usize, e: usize, w: usize, o: usize) -> usize {
    round_up(5 * size_of::<usize>() + 4 + 2 + o + 8 * n + (8 + o + w) * e, align_of_stencil())
}

const fn align_of_stencil() -> usize {
    core::mem::align_of::<usize>()
}

/// Bytes of a `Workspace<T, D, N, E>` with `N = n`, `E = e` and the default limiter capacity
/// `L = N` ([`workspace_bytes_with`] for another `L`): equal to
/// `size_of::<Workspace<T, D, n, e>>()` (tested for both scalars, every dimension and odd and
/// even capacities).
///
/// The formula, with `t = size_of::<T>()`:
///
/// - per particle slot (`n`): both sets' unknowns in the components dimension `D` uses
///   (`2 (3 D + 1) t`: a [`Fields`] holds 10 scalars, the workspace 4, 7 or 10) and their sources
///   (`2 (2 D + 1) t`), the displacement (`D t`), the face mask (`u32`), the lane-shift byte and
///   the zero-source flags of both sets (two bytes), and the four operators' row class and base
///   per target (`4 * 2 * 4`);
/// - per limiter slot (`l = n` here): the characteristic differences (`2 D D t`) and the edge
///   byte;
/// - per entry slot (`e`, the class entries, [`crate::operator::rows`]): the four operators' neighbour
///   offsets and class ends (`4 * 2 * 4`), the two interpolations' weights (`2 t`), the two
///   gradients' weight vectors and own weights (`4 D t`);
/// - per operator five counters, a `u32` and two flags, the gradients' zero own weights
///   (`2 D t`), each operator rounded up to a word.
///
/// For `f64` in 2D that is `312 n + 112 e + 216` bytes plus rounding (1D: `176 n + 80 e + 200`):
/// with the specimen's `e` of a few dozen to a few thousand (a few classes per lattice line)
/// 315-400 bytes per particle, the smaller figure on the larger lattices.
pub const fn workspace_bytes<T: Real, const D: usize>(n: usize, e: usize) -> usize {
    workspace_bytes_with::<T, D>(n, e, n)
}

/// Bytes of a `Workspace<T, D, N, E, L>` with `N = n`, `E = e` and the limiter's capacity
/// `L = l`: equal to `size_of::<Workspace<T, D, n, e, l>>()` (tested like
/// [`workspace_bytes`], which is this with `l = n`).
///
/// The limiter's storage is `l (2 D D t + 1)` bytes (characteristic differences and the edge
/// byte per virtual particle, [`workspace_bytes`]'s formula): with `l = 0`, a workspace for the
/// paper's scheme only, `f64` in 2D takes `247 n + 112 e + 216` bytes plus rounding, 65 bytes
/// per particle less.
///
/// ```
/// use tsph::{workspace_bytes, workspace_bytes_with, Workspace};
///
/// assert_eq!(workspace_bytes_with::<f64, 2>(800, 40, 800), workspace_bytes::<f64, 2>(800, 40));
/// assert_eq!(workspace_bytes_with::<f64, 2>(800, 40, 0), workspace_bytes::<f64, 2>(800, 40) - 800 * 65);
/// assert_eq!(workspace_bytes_with::<f64, 2>(861, 40, 0), core::mem::size_of::<Workspace<f64, 2, 861, 40, 0>>());
/// ```
pub const fn workspace_bytes_with<T: Real, const D: usize>(n: usize, e: usize, l: usize) -> usize {
    let t = size_of::<T>();
    let interp = rows_bytes(n, e, t, 0);
    let grad = rows_bytes(n, e, D * t, D * t);
    // The unknowns of both sets packed (3 D + 1 scalars), their sources packed (2 D + 1), the
    // displacement, the boundary-condition mask (u32) and three flag bytes (lane shifts, zero
    // sources of both sets).
    let particles = n * (2 * size_of::<Packed<T, D>>() + 2 * size_of::<PackedSource<T, D>>() + D * t + size_of::<u32>() + 3);
    // The limiter's characteristic differences (2 D D scalars) and edge byte.
    let limiter = l * (2 * D * D * t + 1);
    round_up(2 * interp + 2 * grad + particles + limiter, align_of_stencil())
}

/// Bytes of a `FemWorkspace<T, N, E>` with `N = n`, `E = e` (the consistent mass matrix, the
/// lumped masses and three [`Fields`] per node for the Jacobi iterations): equal to its
/// `size_of` (tested).
pub const fn fem_workspace_bytes<T: Real>(n: usize, e: usize) -> usize {
    let t = size_of::<T>();
    round_up(stencil_bytes(n, e, t) + n * (t + 3 * size_of::<Fields<T>>()), align_of_stencil())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::workspace::{FemWorkspace, Workspace};

    /// Expected: the formula equals the compiler's layout, for odd and even capacities, both
    /// scalars and every dimension (an exact identity, checked with `size_of`).
    #[test]
    fn workspace_bytes_is_size_of() {
        macro_rules! check {
            ($t:ty, $d:literal, $n:literal, $e:literal) => {
                assert_eq!(
                    workspace_bytes::<$t, $d>($n, $e),
                    size_of::<Workspace<$t, $d, $n, $e>>(),
                    "Workspace<{}, {}, {}, {}>",
                    stringify!($t),
                    $d,
                    $n,
                    $e
                );
                assert_eq!(fem_workspace_bytes::<$t>($n, $e), size_of::<FemWorkspace<$t, $n, $e>>());
            };
        }
        check!(f64, 1, 100, 216);
        check!(f64, 1, 101, 217);
        check!(f32, 1, 100, 216);
        check!(f32, 1, 101, 217);
        check!(f64, 2, 861, 4096);
        check!(f32, 2, 861, 3665);
        check!(f64, 3, 7, 9);
        check!(f32, 3, 7, 9);
        check!(f32, 2, 1, 1);
        check!(f64, 2, 0, 0);
    }

    /// Expected: the formula with the limiter's capacity `L` equals the compiler's layout (an
    /// exact identity, checked with `size_of`), for `L = 0`, `L < N`, `L = N` (the default, so
    /// also [`workspace_bytes`]) and `L > N`, both scalars and every dimension.
    #[test]
    fn workspace_bytes_with_is_size_of() {
        macro_rules! check {
            ($t:ty, $d:literal, $n:literal, $e:literal, $l:literal) => {
                assert_eq!(
                    workspace_bytes_with::<$t, $d>($n, $e, $l),
                    size_of::<Workspace<$t, $d, $n, $e, $l>>(),
                    "Workspace<{}, {}, {}, {}, {}>",
                    stringify!($t),
                    $d,
                    $n,
                    $e,
                    $l
                );
            };
        }
        check!(f64, 1, 100, 216, 0);
        check!(f64, 1, 101, 217, 99);
        check!(f32, 1, 100, 216, 100);
        check!(f32, 1, 101, 217, 0);
        check!(f64, 2, 861, 4096, 0);
        check!(f64, 2, 861, 4096, 800);
        check!(f64, 2, 861, 4096, 861);
        check!(f32, 2, 861, 3665, 0);
        check!(f32, 2, 861, 3665, 861);
        check!(f32, 2, 861, 3665, 863);
        check!(f64, 3, 7, 9, 0);
        check!(f64, 3, 7, 9, 6);
        check!(f32, 3, 7, 9, 0);
        check!(f32, 3, 7, 9, 7);
        check!(f32, 2, 1, 1, 0);
        check!(f64, 2, 0, 0, 0);
        check!(f64, 2, 3, 5, 1);
        // The default `L` is `N`.
        assert_eq!(size_of::<Workspace<f64, 2, 861, 40>>(), size_of::<Workspace<f64, 2, 861, 40, 861>>());
        assert_eq!(workspace_bytes_with::<f32, 3>(7, 9, 7), workspace_bytes::<f32, 3>(7, 9));
        // Without the limiter 2D f64 saves 2 D D 8 + 1 = 65 bytes per particle (N a multiple
        // of 8: no rounding in between).
        assert_eq!(workspace_bytes_with::<f64, 2>(864, 40, 864) - workspace_bytes_with::<f64, 2>(864, 40, 0), 864 * 65);
    }
}
