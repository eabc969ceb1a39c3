//! The storage of a run: the [`Workspace`] (the four precomputed operators and the particles'
//! unknowns, sources, displacements and step masks) and the [`FemWorkspace`] (the consistent
//! mass of the Taylor-Galerkin method and its Jacobi iterates). Both are sized at compile time by
//! const generics and hold only numbers, so the all-zero bit pattern is a valid, empty workspace.
//! How many bytes they take, and what capacities a problem needs, is in [`crate::problem::sizing`].

use crate::limiter::Chars;
use crate::operator::rows::{GradRows, InterpRows};
use crate::state::{Fields, Packed, PackedSource};
use crate::Real;
#[cfg(doc)]
use crate::{boundary::Boundary, limiter::Waves, problem::Problem};

/// The storage a run needs, sized at compile time: `N` particles per set, `E` operator entries
/// (neighbour pairs) per operator, and `L` (default `N`) virtual particles' storage for the
/// limiter ([`Problem::limiter`]). Only numbers: the all-zero bit pattern is a valid (empty)
/// workspace, so a host may allocate a large one zeroed on the heap (`Workspace::boxed()`,
/// feature `alloc`); firmware puts it in a `static` with [`Workspace::new`].
///
/// **The limiter's capacity `L`.** The default `L = N` holds every problem that fits `N` and
/// `E`, with or without a limiter. The paper's scheme (`Limiter::None`) never reads the limiter's
/// storage: `Workspace<T, D, N, E, 0>` holds it with the same results and with
/// `2 D D size_of::<T>() + 1` bytes per particle less (65 in 2D `f64`); [`crate::Solver::new`]
/// refuses a limited problem with more virtual particles than `L` ([`crate::Error::Capacity`],
/// "limiter particles").
///
/// **Size.** `size_of::<Workspace<T, D, N, E, L>>()` is
/// [`crate::workspace_bytes_with`]`::<T, D>(N, E, L)` ([`crate::workspace_bytes`]`::<T, D>(N, E)`
/// for the default `L = N`): per particle slot both sets' unknowns and sources in the
/// components dimension `D` uses (`3 D + 1` and `2 D + 1` scalars, where a [`Fields`] holds
/// 10), the displacement, the face mask (`u32`), the lane-shift byte, the
/// zero-source flags of both sets and the four operators' row class and base per target; per
/// limiter slot (`L`) the characteristic differences (`2 D D` scalars) and an edge byte; per
/// entry slot (`E` counts the operators' row-class entries, [`crate::operator::rows`], not their neighbour
/// pairs) four neighbour offsets and class ends, two scalar and two `D`-vector weights and two
/// own weights. For `f64` on a 64-bit target that is `159 N + 17 L + 80 E + 200` bytes in 1D and
/// `247 N + 65 L + 112 E + 216` in 2D, each operator rounded up to 8 (with `L = N`: `176 N` and
/// `312 N`). The numbers `N`, `E` and `L` a problem needs come from [`Problem::requirements`].
///
/// # Examples
///
/// The paper's bar in a workspace of exactly the size it needs:
///
/// ```
/// use tsph::{cases, Kernel, Material, Model, Solver, Workspace};
///
/// let m = Material::<f64> { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic };
/// let bar = cases::bar(1.0, 100, m, 1.0, 2.5e-3, 5e-5, Kernel::default())?;
/// let need = bar.requirements()?;
/// // 200 neighbour pairs in the largest operator, 6 entries in its row classes.
/// assert_eq!((need.particles, need.operator_entries[2], need.entries), (100, 200, 6));
/// const BYTES: usize = tsph::workspace_bytes::<f64, 1>(100, 6);
/// assert_eq!(core::mem::size_of::<Workspace<f64, 1, 100, 6>>(), BYTES);
/// assert_eq!(BYTES, 18_288); // 176 N + 80 E + 200, each operator rounded up to 8
///
/// let mut ws = Workspace::<f64, 1, 100, 6>::new();
/// let solver = Solver::new(bar.clone(), &mut ws)?;
/// assert_eq!(solver.operator_entries()[2], 200);
///
/// // The paper's scheme without the limiter's storage: 17 bytes per particle less (and the
/// // rounding).
/// assert_eq!(need.limiter_particles, 0);
/// assert_eq!(core::mem::size_of::<Workspace<f64, 1, 100, 6, 0>>(), 16_592);
/// let mut small = Workspace::<f64, 1, 100, 6, 0>::new();
/// let solver = Solver::new(bar.clone(), &mut small)?;
/// assert_eq!(solver.used_bytes(), 16_592); // the workspace sized exactly for the run
///
/// // A limited problem needs `L` >= its 99 virtual particles.
/// let mut limited = bar;
/// limited.limiter = tsph::Limiter::MONOTONE;
/// let e = Solver::new(limited, &mut small).unwrap_err();
/// assert_eq!(e, tsph::Error::Capacity { what: "limiter particles", needed: 99, capacity: 0 });
/// # Ok::<(), tsph::Error>(())
/// ```
#[derive(Debug, Clone, bytemuck::Zeroable)]
pub struct Workspace<T: Real, const D: usize, const N: usize, const E: usize, const L: usize = N> {
    pub(crate) r2v: InterpRows<T, N, E>,
    pub(crate) r2v_grad: GradRows<T, D, N, E>,
    pub(crate) v2r: InterpRows<T, N, E>,
    pub(crate) v2r_grad: GradRows<T, D, N, E>,
    /// The real particles' unknowns at `t^n`, in the components dimension `D` uses.
    pub(crate) real: [Packed<T, D>; N],
    /// The real particles' sources, in the components dimension `D` uses.
    pub(crate) real_src: [PackedSource<T, D>; N],
    /// The virtual particles' unknowns at the half step, in the components dimension `D` uses.
    pub(crate) virt: [Packed<T, D>; N],
    /// Their sources.
    pub(crate) virt_src: [PackedSource<T, D>; N],
    /// Per real particle: 1 when its source is exactly zero (every component `+0` or `-0`), else
    /// 0. A lane group whose neighbours' sources are all zero skips their interpolation: a sum of
    /// finite weights (the operators' conditioning checks keep them finite) times zeros, from
    /// `+0`, is `+0`, the value the interpolation computes.
    pub(crate) real_quiet: [u8; N],
    /// The same for the virtual particles' sources.
    pub(crate) virt_quiet: [u8; N],
    pub(crate) disp: [[T; D]; N],
    /// The boundary conditions acting on each real particle (mask of condition indices,
    /// [`Boundary::mask_of`]), for the boundary data.
    pub(crate) faces: [u32; N],
    /// Per target: bit 0, its step-1 rows (virtual target) are the previous target's moved by
    /// one source index with equal weights; bit 1, the same for its step-2 rows (real target).
    /// Such targets are computed in lane groups ([`crate::num::lanes`]). Bits 2-4 hold the
    /// material index of virtual particle `t`, bits 5-7 that of real particle `t` (zero in a
    /// body of one material; [`crate::Solver::assign_materials`]).
    pub(crate) shift: [u8; N],
    /// Characteristic differences of each virtual particle at the half step (limiter only; `L`
    /// slots).
    pub(crate) chars: [Chars<T, D>; L],
    /// Per virtual particle: which lattice neighbours along each axis it has
    /// ([`Waves::edges`]; limiter only, `L` slots).
    pub(crate) edges: [u8; L],
}

impl<T: Real, const D: usize, const N: usize, const E: usize, const L: usize> Workspace<T, D, N, E, L> {
    /// An empty workspace (usable in a `static`).
    pub const fn new() -> Self {
        Workspace {
            r2v: InterpRows::new(T::ZERO, ()),
            r2v_grad: GradRows::new([T::ZERO; D], [T::ZERO; D]),
            v2r: InterpRows::new(T::ZERO, ()),
            v2r_grad: GradRows::new([T::ZERO; D], [T::ZERO; D]),
            real: [Packed::ZERO; N],
            real_src: [PackedSource::ZERO; N],
            virt: [Packed::ZERO; N],
            virt_src: [PackedSource::ZERO; N],
            real_quiet: [0; N],
            virt_quiet: [0; N],
            disp: [[T::ZERO; D]; N],
            faces: [0; N],
            shift: [0; N],
            chars: [[[[T::ZERO; D]; D]; 2]; L],
            edges: [0; L],
        }
    }
}

impl<T: Real, const D: usize, const N: usize, const E: usize, const L: usize> Default for Workspace<T, D, N, E, L> {
    fn default() -> Self {
        Self::new()
    }
}

/// Extra storage of the Taylor-Galerkin method with a consistent mass: the mass matrix and the
/// Jacobi iterates. Only numbers (zero is a valid empty value), like [`Workspace`].
#[derive(Debug, Clone, bytemuck::Zeroable)]
pub struct FemWorkspace<T: Real, const N: usize, const E: usize> {
    pub(crate) mass: crate::operator::Stencil<T, N, E>,
    pub(crate) lumped: [T; N],
    pub(crate) rhs: [Fields<T>; N],
    pub(crate) x: [Fields<T>; N],
    pub(crate) y: [Fields<T>; N],
}

impl<T: Real, const N: usize, const E: usize> FemWorkspace<T, N, E> {
    /// Empty storage.
    pub const fn new() -> Self {
        FemWorkspace {
            mass: crate::operator::Stencil::new(T::ZERO),
            lumped: [T::ZERO; N],
            rhs: [Fields::ZERO; N],
            x: [Fields::ZERO; N],
            y: [Fields::ZERO; N],
        }
    }
}

impl<T: Real, const N: usize, const E: usize> Default for FemWorkspace<T, N, E> {
    fn default() -> Self {
        Self::new()
    }
}
