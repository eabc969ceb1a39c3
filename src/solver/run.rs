//! The solver's API: a [`Solver`] is a run. [`Solver::new`] (or [`Solver::with_fem`]) validates
//! the [`Problem`], builds the four operators into the [`Workspace`] and sets the initial state;
//! [`Solver::step`] and [`Solver::step_with`] advance one time step (the two Taylor steps
//! themselves are in [`crate::solver::taylor`]); [`Solver::restore`] restarts from a saved state; the
//! accessors ([`Solver::real`], [`Solver::virtual_fields`], [`Solver::displacement`],
//! [`Solver::energy`], ...) read the result. [`StepReport`] is what a step reports, [`Energy`]
//! the real particles' kinetic and strain energy.

use crate::error::{Error, Result, Set};
use crate::exec::{Exec, Serial};
use crate::limiter::{Limiter, Waves};
use crate::problem::Problem;
use crate::state::{stress_count, Fields, Packed, Particles};
use crate::solver::taylor::{self, mark_shifted, sources};
use crate::state::next_step;
use crate::material::{MaterialOf, PerParticle, Props, MAX_MATERIALS, REAL_MATERIAL_BIT, SHIFT_BITS, VIRT_MATERIAL_BIT};
use crate::workspace::{FemWorkspace, Workspace};
use crate::Real;

/// Energy of the real particles (see [`Solver::energy`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy<T> {
    /// Kinetic energy \[J\].
    pub kinetic: T,
    /// Elastic strain energy \[J\].
    pub strain: T,
}

impl<T: Real> Energy<T> {
    /// Kinetic plus strain energy \[J\].
    pub fn total(&self) -> T {
        self.kinetic + self.strain
    }
}

/// What one step reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport<T> {
    /// Time reached \[s\].
    pub time: T,
    /// Largest speed `|v|` over the real particles at the new time and the virtual particles at
    /// the half step \[m/s\].
    pub max_speed: T,
    /// Jacobi iterations of the consistent-mass solve (0 for other methods).
    pub iterations: u32,
}

/// A run: the problem, its workspace and the step counter.
///
/// # Examples
///
/// A few steps of the paper's specimen (section 4.2), then its energy:
///
/// ```
/// use tsph::{cases, Kernel, Material, Model, Set, Solver, Workspace};
///
/// let m = Material { density: 2000.0, young: 8e7, poisson: 0.3, model: Model::Elastic };
/// let p = cases::specimen(0.5, 1.0, 21, 41, m, 1.0, 8e-3, 4e-5, Kernel::default())?;
/// let top = p.lattice.linear_index(Set::Real, &[0, 40]); // (0, height): on the axis, pressed
/// let mut ws = Workspace::<f64, 2, 861, 4096>::boxed();
/// let mut solver = Solver::new(p, &mut ws)?;
/// for _ in 0..10 {
///     solver.step()?;
/// }
/// assert_eq!(solver.steps(), 10);
/// assert_eq!(solver.real().get(top).map(|f| f.v[1]), Some(-1.0)); // the prescribed velocity of the top face
/// assert!(solver.energy().total() > 0.0); // the pressed top has done work
/// # Ok::<(), tsph::Error>(())
/// ```
#[derive(Debug)]
pub struct Solver<'w, T: Real, const D: usize, const N: usize, const E: usize, const L: usize = N> {
    pub(crate) problem: Problem<T, D>,
    pub(crate) ws: &'w mut Workspace<T, D, N, E, L>,
    pub(crate) fem: Option<&'w mut FemWorkspace<T, N, E>>,
    pub(crate) n_real: usize,
    pub(crate) n_virt: usize,
    pub(crate) step: u64,
    pub(crate) failed: Option<Error>,
    /// Particles of more than one material ([`Solver::assign_materials`]): each particle's own
    /// constants in the step.
    pub(crate) multi: bool,
}

/// The first error of the operator builds; if it is a capacity error, with the largest number
/// needed by any of them for the same capacity.
fn largest_need(results: [Result<()>; 4]) -> Result<()> {
    let mut first: Option<Error> = None;
    for r in results {
        match (r, &mut first) {
            (Ok(()), _) => {}
            (Err(e), None) => first = Some(e),
            (
                Err(Error::Capacity { what, needed, .. }),
                Some(Error::Capacity {
                    what: w0,
                    needed: n0,
                    ..
                }),
            ) if what == *w0 => *n0 = (*n0).max(needed),
            (Err(_), Some(_)) => {}
        }
    }
    first.map_or(Ok(()), Err)
}


impl<'w, T: Real, const D: usize, const N: usize, const E: usize, const L: usize> Solver<'w, T, D, N, E, L> {
    /// Validates the problem, builds the four operators (real->virtual and virtual->real
    /// interpolation and gradient), and sets the initial state: everything at rest and
    /// unstressed, then the boundary values at `t = 0`.
    ///
    /// For [`Method::TaylorGalerkin`](crate::Method::TaylorGalerkin) with a consistent mass use [`Solver::with_fem`].
    ///
    /// # Errors
    ///
    /// [`Problem::validate`]'s errors; [`Error::Capacity`] if a particle set has more than `N`
    /// particles or an operator needs more than `E` entries (the error names the exact number
    /// needed; [`Problem::requirements`] tells it before building), or if the problem uses a
    /// limiter and has more than `L` virtual particles (`what: "limiter particles"`; a workspace
    /// with `L = 0` holds the paper's scheme only); [`Error::IllConditioned`] if a
    /// correction matrix stays singular with the largest support; [`Error::Invalid`] for a
    /// consistent-mass Taylor-Galerkin problem (use [`Solver::with_fem`]); an error of the initial
    /// sources ([`Error::NonFiniteState`], [`Error::YieldExhausted`]).
    pub fn new(problem: Problem<T, D>, ws: &'w mut Workspace<T, D, N, E, L>) -> Result<Self> {
        Self::build(problem, ws, None)
    }

    /// As [`Solver::new`], with the extra storage of the consistent-mass Taylor-Galerkin method.
    ///
    /// # Errors
    ///
    /// As [`Solver::new`], and [`Error::Capacity`] if the consistent mass matrix needs more than
    /// `E` entries.
    pub fn with_fem(
        problem: Problem<T, D>,
        ws: &'w mut Workspace<T, D, N, E, L>,
        fem: &'w mut FemWorkspace<T, N, E>,
    ) -> Result<Self> {
        Self::build(problem, ws, Some(fem))
    }

    fn build(
        problem: Problem<T, D>,
        ws: &'w mut Workspace<T, D, N, E, L>,
        mut fem: Option<&'w mut FemWorkspace<T, N, E>>,
    ) -> Result<Self> {
        problem.validate()?;
        let lat = problem.lattice;
        let n_real = lat.len(Set::Real);
        if n_real > N {
            return Err(Error::Capacity {
                what: "real particles",
                needed: n_real,
                capacity: N,
            });
        }
        let choices = problem.method.choices();
        let n_virt = match choices.elements {
            None => {
                let h0 = problem.h0();
                let k = problem.kernel;
                // All four are built even when one overflows, so that a capacity error names the
                // `E` that fits every operator.
                largest_need([
                    ws.r2v.build_mirrored(&lat, Set::Real, Set::Virtual, h0, k.interpolation, k.shape, |_| 0),
                    ws.r2v_grad.build_mirrored(&lat, Set::Real, Set::Virtual, h0, k.gradient, k.shape, |_| 0),
                    ws.v2r.build_mirrored(&lat, Set::Virtual, Set::Real, h0, k.interpolation, k.shape, |i| {
                        problem.symmetry_planes(i)
                    }),
                    ws.v2r_grad.build_mirrored(&lat, Set::Virtual, Set::Real, h0, k.gradient, k.shape, |i| {
                        problem.symmetry_planes(i)
                    }),
                ])?;
                lat.len(Set::Virtual)
            }
            Some(_) if D > 2 => {
                return Err(Error::Invalid {
                    what: "Taylor-Galerkin is implemented in 1D and 2D only (use Method::Tsph in 3D)",
                })
            }
            Some(diagonal) => {
                crate::fem::build_operators(
                    &lat,
                    diagonal,
                    &mut ws.r2v,
                    &mut ws.r2v_grad,
                    &mut ws.v2r,
                    &mut ws.v2r_grad,
                )?;
                if choices.consistent.is_some() {
                    let Some(f) = fem.as_deref_mut() else {
                        return Err(Error::Invalid {
                            what: "a consistent mass needs a FemWorkspace (Solver::with_fem)",
                        });
                    };
                    crate::fem::build_mass(&lat, diagonal, &mut f.mass, &mut f.lumped)?;
                }
                crate::fem::element_count(&lat)
            }
        };
        // The limiter's storage holds `L` virtual particles (`L = 0`: a workspace for the
        // paper's scheme only).
        if problem.limiter != Limiter::None && n_virt > L {
            return Err(Error::Capacity {
                what: "limiter particles",
                needed: n_virt,
                capacity: L,
            });
        }
        // Only the used part of the workspace is touched (a host may hand in a large, lazily
        // zeroed allocation).
        for f in ws.real.iter_mut().take(n_real) {
            *f = Packed::ZERO;
        }
        for (i, m) in ws.faces.iter_mut().take(n_real).enumerate() {
            *m = problem.boundary.mask_of(&lat, i);
        }
        // Every particle of material 0 (`Solver::assign_materials` sets others).
        for m in ws.shift.iter_mut().take(n_real.max(n_virt)) {
            *m = 0;
        }
        mark_shifted(ws, n_real, n_virt);
        for (v, e) in ws.edges.iter_mut().take(n_virt).enumerate() {
            *e = Waves::edges(&lat, v);
        }
        for f in ws.virt.iter_mut().take(n_virt) {
            *f = Packed::ZERO;
        }
        // No virtual source is stored yet (the flag lets a step skip storing a zero source).
        for q in ws.virt_quiet.iter_mut().take(n_virt) {
            *q = 0;
        }
        for d in ws.disp.iter_mut().take(n_real) {
            *d = [T::ZERO; D];
        }
        let mut s = Solver {
            problem,
            ws,
            fem,
            n_real,
            n_virt,
            step: 0,
            failed: None,
            multi: false,
        };
        let (b, l) = (&s.problem.boundary, &s.problem.lattice);
        b.apply_packed(l, T::ZERO, &mut s.ws.real[..n_real]);
        s.real_sources()?;
        Ok(s)
    }

    /// The problem being solved.
    pub fn problem(&self) -> &Problem<T, D> {
        &self.problem
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Current time `n dt` \[s\].
    pub fn time(&self) -> T {
        T::of(self.step as f64) * self.problem.dt
    }

    /// Unknowns of the real particles at the current time, one [`Fields`] per particle (a view:
    /// the workspace stores the components dimension `D` uses; the others read as zero).
    pub fn real(&self) -> Particles<'_, T, D> {
        Particles::of(self.ws.real.get(..self.n_real).unwrap_or(&[]))
    }

    /// Unknowns of the virtual particles at the last half step, one [`Fields`] per particle
    /// (the workspace stores only the components dimension `D` uses; the others are zero here).
    pub fn virtual_fields(&self) -> impl ExactSizeIterator<Item = Fields<T>> + '_ {
        self.ws.virt.get(..self.n_virt).unwrap_or(&[]).iter().map(Packed::unpack)
    }

    /// Displacement of the real particles \[m\].
    pub fn displacement(&self) -> &[[T; D]] {
        self.ws.disp.get(..self.n_real).unwrap_or(&[])
    }

    /// Kinetic and elastic strain energy of the real particles (their Voronoi volumes) [J per unit
    /// cross-section in 1D, per unit thickness in 2D]: `sum V (rho |v|^2 / 2 + sigma : C^-1 : sigma / 2)`
    /// with the isotropic compliance (`sigma^2 / 2E` in 1D). With boundaries that do no work the
    /// exact solution of an elastic problem keeps it constant.
    pub fn energy(&self) -> Energy<T> {
        let lat = &self.problem.lattice;
        let one = &self.problem.material;
        let half = T::of(0.5);
        let mut e = Energy {
            kinetic: T::ZERO,
            strain: T::ZERO,
        };
        for (i, f) in self.real().iter().enumerate() {
            let vol = lat.volume(Set::Real, i);
            let m = if self.multi { self.problem.material_at(self.material_index(Set::Real, i) as usize).unwrap_or(one) } else { one };
            let mut v2 = T::ZERO;
            for k in 0..D {
                v2 += f.v[k] * f.v[k];
            }
            e.kinetic += vol * half * m.density * v2;
            let w = if D == 1 {
                f.s[0] * f.s[0] / (T::of(2.0) * m.young)
            } else {
                let s = &f.s;
                let ss = s[0] * s[0]
                    + s[1] * s[1]
                    + s[2] * s[2]
                    + T::of(2.0) * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]);
                let tr = s[0] + s[1] + s[2];
                ((T::ONE + m.poisson) * ss - m.poisson * tr * tr) / (T::of(2.0) * m.young)
            };
            e.strain += vol * w;
        }
        e
    }

    /// Restores a saved state (for checkpoint and restart): the step count, the real particles'
    /// unknowns and their displacements, as returned by [`Solver::steps`], [`Solver::real`]
    /// (collected into a slice of [`Fields`], e.g. `solver.real().iter().collect::<Vec<_>>()`) and
    /// [`Solver::displacement`]. The next step then gives the same bits as the run that was
    /// saved: the virtual particles and the sources are recomputed from these.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if the arrays do not have the problem's particle count or a state holds
    /// non-zero components the dimension does not use; an error of the restored state's sources
    /// ([`Error::NonFiniteState`], [`Error::YieldExhausted`]).
    pub fn restore(&mut self, step: u64, real: &[Fields<T>], disp: &[[T; D]]) -> Result<()> {
        if real.len() != self.n_real || disp.len() != self.n_real {
            return Err(Error::Invalid {
                what: "restored state has another particle count",
            });
        }
        // Components the dimension does not use must be zero (the step never writes them; the
        // lane groups rely on it): a state with anything else there is not one of this problem.
        let (ns, nv) = (stress_count(D), D.min(3));
        for f in real {
            if f.s.iter().skip(ns).chain(f.v.iter().skip(nv)).any(|x| *x != T::ZERO) {
                return Err(Error::Invalid {
                    what: "restored state has non-zero components the dimension does not use",
                });
            }
        }
        for (dst, src) in self.ws.real.iter_mut().zip(real.iter()) {
            let mut f = *src;
            // -0.0 there becomes +0.0, the value the step itself keeps.
            for x in f.s.iter_mut().skip(ns).chain(f.v.iter_mut().skip(nv)) {
                *x = T::ZERO;
            }
            *dst = Packed::pack(&f);
        }
        for (dst, src) in self.ws.disp.iter_mut().zip(disp.iter()) {
            *dst = *src;
        }
        self.step = step;
        self.failed = None;
        self.real_sources()
    }

    /// Bytes of workspace this run uses: what a workspace sized exactly for it takes, capacities
    /// `N = max(real, virtual)` particles, `E` = the largest operator's class entries
    /// ([`crate::operator::rows::Rows::needed`]) and `L` = the virtual particles with a limiter, 0 without
    /// one: [`crate::workspace_bytes_with`]. (This workspace's own `L` does not enter: a run of
    /// the paper's scheme reports the same bytes in a default workspace as in one with `L = 0`.)
    pub fn used_bytes(&self) -> usize {
        let n = self.n_real.max(self.n_virt);
        let e = [self.ws.r2v.needed(), self.ws.r2v_grad.needed(), self.ws.v2r.needed(), self.ws.v2r_grad.needed()];
        let e = e.iter().copied().max().unwrap_or(0);
        let l = if self.problem.limiter == Limiter::None { 0 } else { self.n_virt };
        crate::problem::sizing::workspace_bytes_with::<T, D>(n, e, l)
    }

    /// Targets computed in lane groups: virtual targets
    /// of step 1 and real targets of step 2 whose rows are shifted copies of the previous
    /// target's, for reporting. (A real target in a group must also lie on no face.)
    pub fn lane_targets(&self) -> [usize; 2] {
        let n = self.n_real.max(self.n_virt);
        let count = |bit: u8| self.ws.shift.iter().take(n).filter(|&&m| m & bit != 0).count();
        [count(1), count(2)]
    }

    /// Switches the lane groups off (every target then takes the scalar path) or back on. For
    /// tests: the results are the same bits either way.
    #[doc(hidden)]
    pub fn set_lane_groups(&mut self, on: bool) {
        if on {
            mark_shifted(self.ws, self.n_real, self.n_virt);
        } else {
            for m in self.ws.shift.iter_mut() {
                *m &= !SHIFT_BITS;
            }
        }
    }

    /// Neighbour pairs stored by the four operators, for reporting.
    pub fn operator_entries(&self) -> [usize; 4] {
        [
            self.ws.r2v.pairs(),
            self.ws.r2v_grad.pairs(),
            self.ws.v2r.pairs(),
            self.ws.v2r_grad.pairs(),
        ]
    }

    /// Row classes and class entries of the four operators (order of
    /// [`Solver::operator_entries`]), for reporting: how few distinct rows the lattice has.
    pub fn operator_classes(&self) -> [(usize, usize); 4] {
        [
            (self.ws.r2v.classes(), self.ws.r2v.entries()),
            (self.ws.r2v_grad.classes(), self.ws.r2v_grad.entries()),
            (self.ws.v2r.classes(), self.ws.v2r.entries()),
            (self.ws.v2r_grad.classes(), self.ws.v2r_grad.entries()),
        ]
    }

    fn real_sources(&mut self) -> Result<()> {
        let mat = self.problem.material;
        let n = self.n_real.min(N);
        let ws = &mut *self.ws;
        let props: Option<[Props<T>; MAX_MATERIALS]> = self.multi.then(|| core::array::from_fn(|k| Props::of(self.problem.material_at(k).unwrap_or(&mat))));
        let moduli = mat.moduli();
        let mats = MaterialOf::<T, true> {
            mat: &mat,
            moduli: &moduli,
            inv_rho: T::ONE / mat.density,
            multi: props.as_ref().map(|props| PerParticle { props, flags: &ws.shift[..], bit: REAL_MATERIAL_BIT }),
        };
        // Set-up work, once per run: the look-up (none for one material) costs nothing here.
        sources::<T, D, Serial, true>(&Serial, &mats, &ws.real[..n], (&mut ws.real_src[..n], &mut ws.real_quiet[..n]), self.problem.dt, self.step, false)
            .map(|_| ())
    }

    /// Gives each particle its material: `of(set, i)` is the index (0 for
    /// [`Problem::material`], `k` for the further material `k` of [`Problem::materials`]) of
    /// particle `i` of `set` (real: the material at its lattice node; virtual: at its cell's
    /// centroid, also where an interface cuts the cell). Call it before the first step (or
    /// before [`Solver::restore`]); the real particles' sources are recomputed. Until it is
    /// called every particle is of material 0, and a problem whose particles are all of
    /// material 0 steps exactly as one of one material (the same operations, the same bits).
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] (`material index`) for an index beyond the problem's materials
    /// (every particle is then of material 0 again); an error of the sources
    /// ([`Error::YieldExhausted`], [`Error::NonFiniteState`]).
    pub fn assign_materials(&mut self, mut of: impl FnMut(Set, usize) -> u8) -> Result<()> {
        let count = self.problem.material_count();
        let (nr, nv) = (self.n_real, self.n_virt);
        let mut any = false;
        let mut bad = false;
        for (t, m) in self.ws.shift.iter_mut().take(nr.max(nv)).enumerate() {
            let v = if t < nv { of(Set::Virtual, t) } else { 0 };
            let r = if t < nr { of(Set::Real, t) } else { 0 };
            bad |= v as usize >= count || r as usize >= count;
            any |= v != 0 || r != 0;
            *m = (*m & SHIFT_BITS) | (v & 7) << VIRT_MATERIAL_BIT | (r & 7) << REAL_MATERIAL_BIT;
        }
        if bad {
            for m in self.ws.shift.iter_mut() {
                *m &= SHIFT_BITS;
            }
            any = false;
        }
        self.multi = any;
        mark_shifted(self.ws, nr, nv);
        if bad {
            return Err(Error::OutOfRange {
                name: "material index",
                requirement: "below the problem's number of materials",
            });
        }
        self.real_sources()
    }

    /// The material index of particle `i` of `set` (0 for a body of one material).
    pub fn material_index(&self, set: Set, i: usize) -> u8 {
        let bit = if set == Set::Real { REAL_MATERIAL_BIT } else { VIRT_MATERIAL_BIT };
        self.ws.shift.get(i).map_or(0, |&m| (m >> bit) & 7)
    }

    /// One full time step `t^n -> t^{n+1}` (both Taylor steps). After an error the solver stays
    /// failed: the state is that of an incomplete step and further calls return the same error.
    ///
    /// # Errors
    ///
    /// [`Error::NonFiniteState`] if a value became non-finite (naming the step, particle set,
    /// particle and field), [`Error::YieldExhausted`] if the yield stress softened to zero without a
    /// residual strength, [`Error::NotConverged`] if the consistent-mass Jacobi iterations did not
    /// converge. After an error the solver stays failed and returns the same error.
    pub fn step(&mut self) -> Result<StepReport<T>> {
        self.step_with(&Serial)
    }

    /// [`Solver::step`] with the loops over target particles run by `exec` (for instance in
    /// parallel on a host). Every output is computed by the same code from the same inputs, and
    /// every sum runs in the same order, so the result is bit-identical with [`Serial`]; errors
    /// are those of the lowest particle index, as in the serial loop.
    ///
    /// # Errors
    ///
    /// As [`Solver::step`].
    pub fn step_with<X: Exec>(&mut self, exec: &X) -> Result<StepReport<T>> {
        if let Some(e) = self.failed {
            return Err(e);
        }
        let r = self.step_inner(exec);
        if let Err(e) = r {
            self.failed = Some(e);
        }
        r
    }

    /// The damping of [`crate::Boundary::damping`] over one step: every real velocity times
    /// `exp(-rate dt)`, then the prescribed velocities at the new time.
    fn damp(&mut self) {
        let rate = self.problem.boundary.damping_rate().f64() * self.problem.dt.f64();
        let factor = T::of(libm::exp(-rate));
        let n = self.n_real.min(self.ws.real.len());
        let (nv, t) = (D.min(3), self.time());
        let masks = self.ws.faces.get(..n).unwrap_or(&[]);
        if let Some(real) = self.ws.real.get_mut(..n) {
            for p in real.iter_mut() {
                let mut f = p.unpack();
                for x in f.v.iter_mut().take(nv) {
                    *x *= factor;
                }
                *p = Packed::pack(&f);
            }
            self.problem.boundary.reapply_velocities(&self.problem.lattice, t, real, masks);
        }
    }

    /// The two Taylor steps of [`Solver::step_with`] (its failure latch aside): [`taylor::step`]
    /// from the current time; the step counts as taken only once the new state's sources exist,
    /// so that after an error `steps()` still names the last good step.
    fn step_inner<X: Exec>(&mut self, exec: &X) -> Result<StepReport<T>> {
        let step = next_step(self.step)?;
        let counts = (self.n_real.min(N), self.n_virt.min(N));
        let t = self.time();
        let (speed2, iterations) = if self.multi {
            taylor::step::<T, X, D, N, E, L, true>(&self.problem, &mut *self.ws, self.fem.as_deref_mut(), (t, step), counts, exec)?
        } else {
            taylor::step::<T, X, D, N, E, L, false>(&self.problem, &mut *self.ws, self.fem.as_deref_mut(), (t, step), counts, exec)?
        };
        self.step = step;
        if self.problem.boundary.damping_rate() > T::ZERO {
            self.damp();
        }
        Ok(StepReport {
            time: self.time(),
            // sqrt is monotone and correctly rounded: the square root of the largest square is
            // the largest speed.
            max_speed: speed2.r_sqrt(),
            iterations,
        })
    }
}
