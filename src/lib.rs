//! Taylor-SPH for shock waves in elasto-viscoplastic solids: a `no_std`, allocation-free solver
//! core.
//!
//! This crate implements the Taylor-SPH method of Mabssout & Herreros, *Taylor-SPH vs
//! Taylor-Galerkin for shock waves in viscoplastic continua* (EJCM 20, 2011): the
//! stress-velocity equations of elastodynamics with Perzyna viscoplasticity, integrated by a
//! two-step Taylor scheme (eq. 31-34) on two particle sets, with corrected SPH operators
//! (eq. 28-30). The paper's baselines, Taylor-Galerkin FEM and Newmark's method, run on the same
//! storage model ([`fem`], [`newmark`]).
//!
//! The core knows nothing of files or clocks: it is `#![no_std]`, allocates nothing, never
//! panics, and gives the same bits on x86_64, wasm32 and thumbv7em. Every fallible call
//! returns a [`Result`] with a `Copy` [`Error`] that names the bad parameter or the particle.
//!
//! # Example: the paper's elastic bar
//!
//! A 1 m bar of 100 real particles, pushed at `x = 0` with 1 m/s for 2.5 ms and fixed at
//! `x = L` (section 4.1.1). The reflected pulse doubles the stress at the wall to `-2 rho c v0 =
//! -8e5 Pa` (compression is negative):
//!
//! ```
//! use tsph::{Boundary, Face, Kernel, Lattice, Limiter, Material, Materials, Method, Model, Problem, Solver, TimeFunction, Workspace};
//!
//! let mut boundary = Boundary::new();
//! boundary.velocity(Face::low(0), 0, TimeFunction::Pulse { value: 1.0, duration: 2.5e-3 })?;
//! boundary.fixed(Face::high(0), 1)?;
//! let problem = Problem {
//!     lattice: Lattice::new([100], [1.0])?,
//!     material: Material { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic },
//!     materials: Materials::new(), // one material
//!     boundary,
//!     dt: 5e-5,
//!     kernel: Kernel::default(),
//!     method: Method::Tsph,
//!     allow_unstable: false,
//!     limiter: Limiter::None, // the paper's scheme; `Limiter::MONOTONE` captures shocks
//! };
//! // 100 particles per set, 256 neighbour pairs per operator (the bar needs 216).
//! let mut ws = Workspace::<f64, 1, 100, 256>::new();
//! let mut solver = Solver::new(problem, &mut ws)?;
//! while solver.time() < 6e-3 { // on the reflected plateau
//!     solver.step()?;
//! }
//! let wall = solver.real().get(99).map_or(0.0, |f| f.s[0]);
//! assert!((wall + 8e5).abs() < 0.02 * 8e5, "{wall}");
//! # Ok::<(), tsph::Error>(())
//! ```
//!
//! # Concepts
//!
//! Configuration is kept apart from the state a step changes:
//!
//! - A [`Problem`] is everything that defines a run and never changes: the [`Lattice`] (a
//!   structured lattice of real particles with the virtual particles at its cell centroids), the
//!   [`Material`] (elastic or [`Perzyna`]), the [`Boundary`] conditions on the lattice's
//!   [`Face`]s (velocity or stress components as [`TimeFunction`]s), the time step, the
//!   [`Kernel`] (smoothing length and the forms of eq. 28 and 29) and the [`Method`] (TSPH or
//!   Taylor-Galerkin). [`cases`] builds the paper's problems. (Module [`problem`].)
//! - A [`Workspace`] is the storage of a run: the four precomputed operators and the particles'
//!   unknowns and sources (in the components the dimension uses; read them as [`Fields`] through
//!   [`Solver::real`]). Its capacities are const generics (see below); it holds only numbers. (Module
//!   [`workspace`].)
//! - A [`Solver`] is a run: [`Solver::new`] validates the problem and builds the operators into
//!   the workspace, [`Solver::step`] advances one time step, and [`Solver::real`],
//!   [`Solver::virtual_fields`], [`Solver::displacement`] and [`Solver::energy`] read the
//!   result. [`Solver::step_with`] runs the loops over particles on an executor ([`Exec`]),
//!   for instance a thread pool, with bit-identical results. (Module [`solver`]; the two Taylor
//!   steps themselves, eq. 31-34, are in [`taylor`].)
//! - [`Fields`] are one particle's unknowns: Cauchy stress `s` (`xx, yy, zz, xy, yz, zx`, Pa,
//!   tension positive), velocity `v` (m/s) and the equivalent viscoplastic strain `evp`.
//! - A [`Probe`] samples a field at a point; [`Checksum`] hashes a history to the bit.
//!
//! Units are SI throughout.
//!
//! # Capacities
//!
//! `Workspace<T, D, N, E>` is sized at compile time: `T` the scalar (`f64`, or `f32` for an
//! FPU), `D` the dimension, `N` particles per set (at least the larger of the real and the
//! virtual particle counts), `E` neighbour pairs per operator (at least the largest of the four
//! operators). [`Problem::requirements`] computes both exactly before anything is built, and
//! [`workspace_bytes`] (a `const fn`) what the workspace then takes; a problem that does not fit
//! is refused by [`Solver::new`] with an [`Error::Capacity`] that names the exact number needed.
//! A fifth parameter `L`, the limiter's particle capacity, defaults to `N`; a workspace for the
//! paper's scheme only may set `L = 0` and save the limiter's storage ([`Workspace`],
//! [`workspace_bytes_with`]).
//!
//! ```
//! # use tsph::{cases, workspace_bytes, Kernel, Material, Model};
//! let m = Material::<f64> { density: 2000.0, young: 8e7, poisson: 0.3, model: Model::Elastic };
//! let specimen = cases::specimen(0.5, 1.0, 21, 41, m, 1.0, 8e-3, 4e-5, Kernel::default())?;
//! let need = specimen.requirements()?;
//! assert_eq!((need.real, need.virtual_particles), (861, 800));
//! assert!(need.fits::<861, 4096>());
//! assert!(need.workspace_bytes::<f64, 2>() <= workspace_bytes::<f64, 2>(861, 4096));
//! # Ok::<(), tsph::Error>(())
//! ```
//!
//! The all-zero bit pattern is a valid, empty workspace (every storage type is [`Zeroable`]):
//! firmware puts it in a `static` ([`Workspace::new`] is a `const fn`, and the zeroed value lands
//! in `.bss`), a host allocates it zeroed on the heap with `Workspace::boxed()` (feature
//! `alloc`), which never touches the stack.
//!
//! # Features
//!
//! - `alloc`: `Workspace::boxed()`, `FemWorkspace::boxed()`, `NewmarkWorkspace::boxed()` and
//!   `boxed_zeroed()`: large workspaces on the heap, zeroed in place, without `unsafe`.
//! - `std`: conveniences for hosts only; nothing numeric depends on it.
//!
//! Without features the crate needs neither `std` nor an allocator (it builds for
//! `thumbv7em-none-eabihf`).
//!
//! # Further reading
//!
//! The repository's `docs/` folder: `docs/method.md` (the scheme and where it departs from the
//! printed equations), `docs/validation.md` (every measured accuracy figure),
//! `docs/performance.md`, `docs/embedding.md` (firmware and WASM, sizes) and `docs/guide.md`
//! (the `tsph` command that drives this core from case files).

#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
// Every fallible public function says how it fails.
#![warn(clippy::missing_errors_doc)]
// Numerical loops index several arrays in lockstep over component ranges; iterator chains would
// hide the equations. Negated comparisons (`!(x > 0)`) are deliberate: they are true for NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]
// `derive(Zeroable)` repeats the generic bounds of the storage types in a where clause.
#![allow(clippy::multiple_bound_locations)]

#[cfg(any(feature = "std", test))]
extern crate std;

pub mod boundary;
#[cfg(feature = "alloc")]
pub mod boxed;
pub mod domain;
pub mod error;
pub mod exec;
pub mod fem;
pub mod limiter;
pub mod material;
pub mod num;
pub mod operator;
pub mod probe;
pub mod problem;
pub mod solver;
pub mod state;
pub mod workspace;

// The module paths of the flat layout, kept so that `tsph::lattice::Lattice` and the like still
// name what they named.
pub use domain::{lattice, shape};
pub use fem::newmark;
pub use operator::{kernel, rows};
pub use problem::{cases, sizing};
pub use solver::taylor;

pub use boundary::{Boundary, Component, Condition, TimeFunction};
#[cfg(feature = "alloc")]
pub use boxed::{boxed_zeroed, try_boxed_zeroed};
/// Types whose all-zero bit pattern is a valid value (from `bytemuck`): every scalar and every
/// workspace type of the core.
pub use bytemuck::Zeroable;
pub use error::{Error, Field, Result, Set};
pub use kernel::KernelShape;
pub use lattice::{Face, Lattice};
pub use limiter::Limiter;
pub use material::{Material, Materials, Model, Perzyna, MAX_MATERIALS};
pub use newmark::{Newmark, NewmarkBar, NewmarkWorkspace};
pub use operator::{Gradient, Interpolation, SymmetryPlanes};
pub use probe::{Checksum, Probe};
pub use sizing::{fem_workspace_bytes, workspace_bytes, workspace_bytes_with, Requirements};
pub use num::Real;
pub use state::{Fields, Particles, ParticlesIter};
pub use fem::{Diagonal, Mass};
pub use exec::{Exec, Parts, Serial};
pub use problem::{Kernel, Method, Problem};
pub use solver::{Energy, Solver, StepReport};
pub use workspace::{FemWorkspace, Workspace};

/// The README's code blocks, compiled and run as doctests so that the README cannot drift.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
