//! The problem definition: everything that defines a run and never changes ([`Problem`]), the
//! spatial method ([`Method`]) and the SPH kernel settings ([`Kernel`]), with the checks made
//! before anything is built ([`Problem::validate`]) and what the problem says about its time step
//! ([`Problem::stability_limit`], [`Problem::courant`]) and its supports ([`Problem::h0`],
//! [`Problem::mirrors`], [`Problem::symmetry_planes`]). What a problem needs of a workspace is in
//! [`crate::problem::sizing`] ([`Problem::requirements`]).

pub mod cases;
mod method;
pub mod sizing;

pub use method::{Mass, Method};
pub(crate) use method::Choices;

use crate::boundary::Boundary;
use crate::error::{positive, Error, Result};
use crate::operator::kernel::KernelShape;
use crate::domain::lattice::Lattice;
use crate::limiter::Limiter;
use crate::material::{Material, Materials};
use crate::operator::{Gradient, Interpolation, SymmetryPlanes};
use crate::Real;

/// Smoothing length and correction forms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kernel<T> {
    /// `h0 / dx` (dx: the smallest lattice spacing). Default 0.6: the support `2 h0 = 1.2 dx`
    /// covers only the nearest particles of the other set (docs/method.md, "Smoothing length").
    pub h_over_dx: T,
    /// Form of eq. 28.
    pub interpolation: Interpolation,
    /// Form of eq. 29.
    pub gradient: Gradient,
    /// Supports of the real particles on symmetry faces.
    pub symmetry: SymmetryPlanes,
    /// The kernel's extension to several dimensions: radial (eq. 24, default) or the separable
    /// product of 1D kernels ([`KernelShape`]).
    pub shape: KernelShape,
}

impl<T: Real> Default for Kernel<T> {
    fn default() -> Self {
        Kernel {
            h_over_dx: T::of(0.6),
            interpolation: Interpolation::Linear,
            gradient: Gradient::Difference,
            symmetry: SymmetryPlanes::Auto,
            shape: KernelShape::Radial,
        }
    }
}

/// Everything that defines a run: configuration, never changed by a step.
///
/// # Examples
///
/// The paper's elastic bar from [`crate::problem::cases::bar`], and what it says about its time step:
///
/// ```
/// use tsph::{cases, Kernel, Material, Model};
///
/// let m = Material::<f64> { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic };
/// let p = cases::bar(1.0, 100, m, 1.0, 2.5e-3, 5e-5, Kernel::default())?;
/// p.validate()?;
/// assert!((p.courant() - 0.99).abs() < 1e-9); // c dt / dx = 200 * 5e-5 * 99
/// assert!((p.stability_limit() - 1.0 / 99.0 / 200.0).abs() < 1e-15);
/// # Ok::<(), tsph::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Problem<T: Real, const D: usize> {
    /// Particle sets.
    pub lattice: Lattice<T, D>,
    /// Material (material 0: of every particle in a body of one material).
    pub material: Material<T>,
    /// The further materials of a body of several (indices 1, 2, ...; empty for one material).
    /// Which particle is of which is the workspace's, set by
    /// [`crate::Solver::assign_materials`].
    pub materials: Materials<T>,
    /// Boundary conditions.
    pub boundary: Boundary<T>,
    /// Time step \[s\].
    pub dt: T,
    /// Kernel settings (TSPH).
    pub kernel: Kernel<T>,
    /// Spatial method.
    pub method: Method,
    /// Accept a time step above the stability limit (see [`Problem::stability_limit`]).
    pub allow_unstable: bool,
    /// Shock capturing of the half step ([`Limiter::None`]: the paper's scheme).
    pub limiter: Limiter,
}

impl<T: Real, const D: usize> Problem<T, D> {
    /// `true` if the real particles on symmetry faces take mirror images into their supports
    /// ([`SymmetryPlanes`]; `Auto` mirrors with a limited half step).
    #[inline]
    pub fn mirrors(&self) -> bool {
        match self.kernel.symmetry {
            SymmetryPlanes::Auto => self.limiter != Limiter::None,
            SymmetryPlanes::Mirror => true,
            SymmetryPlanes::Grow => false,
        }
    }

    /// The symmetry planes through real particle `i` that its supports mirror across (see
    /// [`Problem::mirrors`] and [`Boundary::symmetry_planes`]); 0 when the problem does not
    /// mirror.
    #[inline]
    pub fn symmetry_planes(&self, i: usize) -> u8 {
        if self.mirrors() {
            self.boundary.symmetry_planes(&self.lattice, i)
        } else {
            0
        }
    }

    /// Checks every parameter; the error names the first bad one.
    ///
    /// # Errors
    ///
    /// [`Material::validate`]'s errors; [`Error::NonFinite`] or [`Error::OutOfRange`] for `dt`,
    /// `h_over_dx` (0.5 to 4), `jacobi_tolerance` (in (0, 1)), `jacobi_max_iterations` (at least 1),
    /// and `dt` above [`Problem::stability_limit`] unless `allow_unstable`; [`Boundary::validate`]'s
    /// errors.
    pub fn validate(&self) -> Result<()> {
        self.material.validate()?;
        for k in 1..=self.materials.len() {
            if let Some(m) = self.materials.get(k) {
                m.validate()?;
            }
        }
        if !self.materials.is_empty() && self.method != Method::Tsph {
            return Err(Error::OutOfRange {
                name: "material",
                requirement: "one material for the Taylor-Galerkin method (several need method = tsph)",
            });
        }
        positive("dt", self.dt)?;
        positive("h_over_dx", self.kernel.h_over_dx)?;
        if self.kernel.h_over_dx < T::of(0.5) {
            // Below 0.5 the support 2h no longer reaches the nearest particle of the other set.
            return Err(Error::OutOfRange {
                name: "h_over_dx",
                requirement: "at least 0.5 (the support must reach the other particle set)",
            });
        }
        if self.kernel.h_over_dx > T::of(4.0) {
            return Err(Error::OutOfRange {
                name: "h_over_dx",
                requirement: "at most 4",
            });
        }
        let choices = self.method.choices();
        if let Some((tolerance, max_iterations)) = choices.consistent {
            if !(tolerance > 0.0 && tolerance < 1.0) {
                return Err(Error::OutOfRange {
                    name: "jacobi_tolerance",
                    requirement: "in (0, 1)",
                });
            }
            if max_iterations == 0 {
                return Err(Error::OutOfRange {
                    name: "jacobi_max_iterations",
                    requirement: "at least 1",
                });
            }
        }
        if self.limiter != Limiter::None && choices.elements.is_some() {
            if D != 1 {
                return Err(Error::OutOfRange {
                    name: "limiter",
                    requirement: "none for the Taylor-Galerkin method in 2D and 3D (the limiter needs one half-step value per lattice cell)",
                });
            }
            if choices.consistent.is_some() {
                // The consistent-mass solve after the limited step is anti-diffusive again
                // (measured: 31 % overshoot on the paper's bar at C = 0.198).
                return Err(Error::OutOfRange {
                    name: "limiter",
                    requirement: "none for the consistent-mass Taylor-Galerkin method (use fem.mass = lumped)",
                });
            }
        }
        let limit = self.stability_limit();
        if self.dt > limit * T::of(1.0 + 1e-12) && !self.allow_unstable {
            return Err(Error::OutOfRange {
                name: "dt",
                requirement: "at most the stability limit (see Problem::stability_limit), unless allow_unstable",
            });
        }
        self.boundary.validate::<D>()
    }

    /// Largest stable time step \[s\]: `C_max min(dx) / c` with `c` the fastest wave speed and
    /// `C_max = 1` for TSPH and the lumped Taylor-Galerkin (von Neumann analysis of the two-step
    /// scheme with nearest-neighbour support, 1D and the 2D staggered lattice alike), `1/sqrt(3)`
    /// for the consistent-mass Taylor-Galerkin.
    pub fn stability_limit(&self) -> T {
        let c_max = if self.method.choices().consistent.is_some() { T::ONE / T::of(3.0).r_sqrt() } else { T::ONE };
        c_max * self.lattice.min_spacing() / self.wave_speed()
    }

    /// The fastest longitudinal wave speed of the problem's materials \[m/s\]
    /// ([`Material::wave_speed`]; of [`Problem::material`] alone for a body of one material).
    pub fn wave_speed(&self) -> T {
        let mut c = self.material.wave_speed(D);
        for k in 1..=self.materials.len() {
            if let Some(m) = self.materials.get(k) {
                c = c.r_max(m.wave_speed(D));
            }
        }
        c
    }

    /// Material `index` (0 is [`Problem::material`], then the further [`Problem::materials`]).
    pub fn material_at(&self, index: usize) -> Option<&Material<T>> {
        if index == 0 {
            Some(&self.material)
        } else {
            self.materials.get(index)
        }
    }

    /// Number of materials, [`Problem::material`] included.
    pub fn material_count(&self) -> usize {
        1 + self.materials.len()
    }

    /// Smoothing length `h0` \[m\].
    pub fn h0(&self) -> T {
        self.kernel.h_over_dx * self.lattice.min_spacing()
    }

    /// Courant number `c dt / dx` of the fastest wave on the smallest spacing.
    pub fn courant(&self) -> T {
        self.wave_speed() * self.dt / self.lattice.min_spacing()
    }
}
