//! The steppers: one per method family ([`SphRun`] for TSPH and Taylor-Galerkin, [`NewmarkRun`]),
//! built once per run on a workspace of the case's tier ([`dispatch`], [`with_solver`]), and what
//! the run needs of each ([`Stepper`]).

use crate::case::limits::{BAR_CAPACITY, BAR_ENTRIES, BLOCK_CAPACITY, BLOCK_ENTRIES, SPECIMEN_CAPACITY, SPECIMEN_ENTRIES};
use crate::case::setup::{Geometry, Setup};
use crate::case::file::InputError;
use crate::error::RunError;
use crate::outputs::snapshot::Snapshot;
use tsph::{Fields, Probe, Real, Set, Solver, Workspace};

pub(crate) fn setup_error(what: &str, e: tsph::Error) -> RunError {
    RunError::Input(InputError {
        location: String::new(),
        message: format!("{what}: {e}{}", crate::case::setup::setup_hint(&e)),
    })
}

/// Builds the case's core problem in its scalar type and dimension and drops it: a refusal of the
/// core ("building the problem") comes back before anything is written or claimed.
pub(crate) fn check_problem(s: &Setup) -> Result<(), RunError> {
    fn build<T: Real, const D: usize>(s: &Setup) -> Result<(), RunError> {
        s.problem::<T, D>().map(drop).map_err(|e| setup_error("building the problem", e))
    }
    match (s.geometry.dim(), s.precision == "f32") {
        (1, true) => build::<f32, 1>(s),
        (1, false) => build::<f64, 1>(s),
        (3, true) => build::<f32, 3>(s),
        (3, false) => build::<f64, 3>(s),
        (_, true) => build::<f32, 2>(s),
        (_, false) => build::<f64, 2>(s),
    }
}

/// A zeroed workspace on the heap. Pages the run never touches are never committed.
pub(crate) fn workspace<T: Real, const D: usize, const N: usize, const E: usize>() -> Result<Box<Workspace<T, D, N, E>>, RunError> {
    zeroed()
}

/// A zeroed core storage type on the heap, or an error if the memory is refused (see
/// [`crate::run::alloc::try_zeroed`]: only for the core's workspaces).
pub fn zeroed<W: tsph::Zeroable>() -> Result<Box<W>, RunError> {
    crate::run::alloc::try_zeroed::<W>("the solver's workspace")
}

/// What the run loop needs of a method.
pub(crate) trait Stepper {
    /// One step: the largest speed and the solver iterations it took.
    fn step(&mut self) -> Result<(f64, u32), tsph::Error>;
    /// Steps taken.
    fn steps(&self) -> u64;
    /// The probe samples now, in probe order.
    fn sample(&self) -> Vec<f64>;
    /// Largest speed now.
    fn speed_now(&self) -> f64;
    /// `true` if any viscoplastic flow has happened.
    fn yielded(&self) -> bool;
    /// The real particles now (for VTU and fields.csv), where the method has them.
    fn snapshot(&self) -> Option<Snapshot>;
    /// The state arrays, for a checkpoint.
    fn save(&self) -> Vec<Vec<f64>>;
    /// Restores a state saved by `save` at step `step`.
    fn restore(&mut self, step: u64, state: &[Vec<f64>]) -> Result<(), tsph::Error>;
    /// The reference position [m] of the particle an error names, if it names one.
    fn locate(&self, _e: &tsph::Error) -> Option<Vec<f64>> {
        None
    }
    /// The energy ledger so far, where the method keeps one.
    fn ledger(&self) -> Option<&crate::run::energy::Ledger> {
        None
    }
    /// Takes the largest principal strain of the state now into the run's largest so far.
    fn track_strain(&mut self) {}
    /// The largest absolute principal strain of the states tracked so far, the step it was
    /// reached at and the particle's reference position, where the method has particles.
    fn max_strain(&self) -> Option<StrainPeak> {
        None
    }
}

/// The largest absolute principal strain of a run ([`Stepper::max_strain`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StrainPeak {
    /// The strain [-].
    pub value: f64,
    /// The step it was reached at.
    pub step: u64,
    /// The particle's reference position [m] (one number per axis).
    pub at: Vec<f64>,
}

/// The particle an error names: its set and index.
pub(crate) fn named_particle(e: &tsph::Error) -> Option<(Set, usize)> {
    match *e {
        tsph::Error::NonFiniteState { set, particle, .. } | tsph::Error::YieldExhausted { set, particle, .. } => Some((set, particle)),
        tsph::Error::IllConditioned { set, particle } => Some((set, particle)),
        _ => None,
    }
}

const BAD_STATE: tsph::Error = tsph::Error::Invalid {
    what: "checkpoint state does not match the case",
};

pub(crate) struct SphRun<'w, T: Real, const D: usize, const N: usize, const E: usize> {
    pub(crate) solver: Solver<'w, T, D, N, E>,
    pub(crate) probes: Vec<Probe<T>>,
    /// Per probe: a reaction on a face instead of a point value.
    pub(crate) reactions: Vec<Option<(tsph::Face, bool)>>,
    pub(crate) ledger: crate::run::energy::Ledger,
    /// The total strain's gradient operator ([`crate::outputs::strain`]).
    pub(crate) strain: crate::outputs::strain::StrainOp,
    /// Per probe: a strain probe's interpolation weights over the real particles and its
    /// component ([`strain_probes_of`]).
    pub(crate) strain_probes: Vec<Option<StrainProbe>>,
    /// The largest principal strain so far: value, step, particle.
    pub(crate) strain_max: (f64, u64, usize),
}

/// A probe of a strain component: the interpolation weights of its point over the real
/// particles and the component (layout `xx, yy, zz, xy, yz, zx`).
#[derive(Debug, Clone)]
pub(crate) struct StrainProbe {
    weights: Vec<(usize, f64)>,
    component: usize,
}

impl<'w, T: Real, const D: usize, const N: usize, const E: usize> SphRun<'w, T, D, N, E> {
    /// Builds the stepper of an open solver: probes, the ledger's first row, the strain.
    pub(crate) fn new(s: &Setup, solver: Solver<'w, T, D, N, E>, h0: T, lat: &tsph::Lattice<T, D>) -> Result<Self, RunError> {
        let probes = probes_of(s, lat, h0)?;
        let mut ledger = crate::run::energy::Ledger::default();
        ledger.record(&solver);
        let reactions = s.probes.iter().map(|p| p.reaction).collect();
        let strain = crate::outputs::strain::StrainOp::build(lat, h0, solver.problem().kernel.shape);
        let strain_probes = strain_probes_of(s, lat, h0)?;
        Ok(SphRun { solver, probes, reactions, ledger, strain, strain_probes, strain_max: (0.0, 0, 0) })
    }

    /// The displacement of real particle `j`, 3 components.
    fn disp3(&self, j: usize) -> [f64; 3] {
        let u = self.solver.displacement().get(j).copied().unwrap_or([T::ZERO; D]);
        core::array::from_fn(|k| if k < D { u[k].f64() } else { 0.0 })
    }
}

impl<T: Real, const D: usize, const N: usize, const E: usize> Stepper for SphRun<'_, T, D, N, E> {
    fn step(&mut self) -> Result<(f64, u32), tsph::Error> {
        let r = self.solver.step_with(&crate::run::par::host_exec())?;
        self.ledger.record(&self.solver);
        Ok((r.max_speed.f64(), r.iterations))
    }
    fn ledger(&self) -> Option<&crate::run::energy::Ledger> {
        Some(&self.ledger)
    }
    fn steps(&self) -> u64 {
        self.solver.steps()
    }
    fn sample(&self) -> Vec<f64> {
        self.probes
            .iter()
            .zip(self.reactions.iter())
            .zip(self.strain_probes.iter())
            .map(|((p, r), e)| match (r, e) {
                (Some((face, mean)), _) => crate::case::faces::reaction_of(&self.solver, *face, *mean),
                (None, Some(e)) => e.weights.iter().map(|&(j, w)| w * self.strain.at(j, &|k| self.disp3(k))[e.component]).sum(),
                (None, None) => p.sample(self.solver.real()).f64(),
            })
            .collect()
    }
    fn track_strain(&mut self) {
        let (e, i) = self.strain.max_principal(&|k| self.disp3(k));
        if e > self.strain_max.0 {
            self.strain_max = (e, self.solver.steps(), i);
        }
    }
    fn max_strain(&self) -> Option<StrainPeak> {
        let (value, step, i) = self.strain_max;
        let lat = &self.solver.problem().lattice;
        let at = if i < lat.len(Set::Real) { lat.position(Set::Real, i).iter().map(|x| x.f64()).collect() } else { Vec::new() };
        Some(StrainPeak { value, step, at })
    }
    fn speed_now(&self) -> f64 {
        self.solver
            .real()
            .iter()
            .map(|f| (0..D).map(|k| f.v[k].f64() * f.v[k].f64()).sum::<f64>().sqrt())
            .fold(0.0, f64::max)
    }
    fn yielded(&self) -> bool {
        self.solver.real().iter().any(|f| f.evp > T::ZERO)
    }
    fn snapshot(&self) -> Option<Snapshot> {
        Some(crate::outputs::strain::with_strain(Snapshot::of(&self.solver), &self.strain))
    }
    fn save(&self) -> Vec<Vec<f64>> {
        let mut f = Vec::with_capacity(10 * self.solver.real().len());
        for x in self.solver.real() {
            f.extend(x.s.iter().chain(x.v.iter()).map(|v| v.f64()));
            f.push(x.evp.f64());
        }
        let d = self.solver.displacement().iter().flat_map(|u| u.iter().map(|v| v.f64())).collect();
        let (e, at, i) = self.strain_max;
        vec![f, d, self.ledger.save(), vec![e, at as f64, i as f64]]
    }
    fn restore(&mut self, step: u64, state: &[Vec<f64>]) -> Result<(), tsph::Error> {
        let (f, d, ledger, strain) = match state {
            [f, d] => (f, d, None, None),
            [f, d, l] => (f, d, Some(crate::run::energy::Ledger::restore(l).ok_or(BAD_STATE)?), None),
            [f, d, l, e] => (f, d, Some(crate::run::energy::Ledger::restore(l).ok_or(BAD_STATE)?), Some(e)),
            _ => return Err(BAD_STATE),
        };
        // The largest strain before the checkpoint (value, step, particle).
        self.strain_max = match strain.map(Vec::as_slice) {
            None => (0.0, 0, 0),
            Some(&[e, at, i]) if e.is_finite() && e >= 0.0 && at >= 0.0 && at <= step as f64 && i >= 0.0 && (i as usize) < self.solver.real().len() => (e, at as u64, i as usize),
            Some(_) => return Err(BAD_STATE),
        };
        let n = self.solver.real().len();
        if f.len() != 10 * n || d.len() != D * n {
            return Err(BAD_STATE);
        }
        let real: Vec<Fields<T>> = f
            .chunks_exact(10)
            .map(|c| Fields {
                s: core::array::from_fn(|k| T::of(c[k])),
                v: core::array::from_fn(|k| T::of(c[6 + k])),
                evp: T::of(c[9]),
            })
            .collect();
        let disp: Vec<[T; D]> = d.chunks_exact(D).map(|c| core::array::from_fn(|k| T::of(c[k]))).collect();
        self.solver.restore(step, &real, &disp)?;
        // The ledger goes on from the checkpoint's, so that energy.csv of a resumed run is the
        // uninterrupted run's (a checkpoint without one starts it at the restored state).
        match ledger {
            Some(mut l) if l.rows.len() as u64 == step + 1 => {
                l.rebase(&self.solver);
                self.ledger = l;
            }
            Some(_) => return Err(BAD_STATE),
            None => {
                self.ledger = crate::run::energy::Ledger::default();
                self.ledger.record(&self.solver);
            }
        }
        Ok(())
    }
    fn locate(&self, e: &tsph::Error) -> Option<Vec<f64>> {
        let (set, i) = named_particle(e)?;
        let lat = &self.solver.problem().lattice;
        (i < lat.len(set)).then(|| lat.position(set, i).iter().map(|x| x.f64()).collect())
    }
}

pub(crate) struct NewmarkRun<'w, T: Real, const N: usize> {
    pub(crate) nm: tsph::Newmark<'w, T, N>,
    pub(crate) probes: Vec<(tsph::Field, T)>,
}

impl<T: Real, const N: usize> Stepper for NewmarkRun<'_, T, N> {
    fn step(&mut self) -> Result<(f64, u32), tsph::Error> {
        self.nm.step().map(|v| (v.f64(), 0))
    }
    fn steps(&self) -> u64 {
        self.nm.steps()
    }
    fn sample(&self) -> Vec<f64> {
        self.probes.iter().map(|&(f, x)| self.nm.sample(f, x).f64()).collect()
    }
    fn speed_now(&self) -> f64 {
        self.nm.max_speed().f64()
    }
    fn yielded(&self) -> bool {
        let n = self.nm.elements();
        (0..n).any(|e| self.nm.element_evp(e) > T::ZERO)
    }
    fn snapshot(&self) -> Option<Snapshot> {
        None
    }
    fn save(&self) -> Vec<Vec<f64>> {
        self.nm.state().iter().map(|a| a.iter().map(|v| v.f64()).collect()).collect()
    }
    fn restore(&mut self, step: u64, state: &[Vec<f64>]) -> Result<(), tsph::Error> {
        if state.len() != 7 {
            return Err(BAD_STATE);
        }
        let conv: Vec<Vec<T>> = state.iter().map(|a| a.iter().map(|&v| T::of(v)).collect()).collect();
        let arrays: [&[T]; 7] = core::array::from_fn(|k| conv[k].as_slice());
        self.nm.restore(step, arrays)
    }
}

/// A computation over a solver of any workspace tier: see [`dispatch`].
pub(crate) trait Tiered {
    /// What it returns.
    type Out;
    /// Runs it with the scalar type `T`, dimension `D` and capacities `N`, `E`.
    fn go<T: Real, const D: usize, const N: usize, const E: usize>(self, s: &Setup) -> Result<Self::Out, RunError>;
}

/// Calls `job` with the workspace tier of an SPH case: its scalar type and dimension, and the
/// small capacities of [`crate::run::alloc`] if `small`, else those of its kind.
pub(crate) fn dispatch<J: Tiered>(s: &Setup, small: bool, job: J) -> Result<J::Out, RunError> {
    use crate::case::limits::{SMALL, SMALL_ENTRIES as SE};
    match (s.geometry.dim(), s.precision == "f32", small) {
        (1, true, true) => job.go::<f32, 1, SMALL, SE>(s),
        (1, false, true) => job.go::<f64, 1, SMALL, SE>(s),
        (3, true, true) => job.go::<f32, 3, SMALL, SE>(s),
        (3, false, true) => job.go::<f64, 3, SMALL, SE>(s),
        (3, true, false) => job.go::<f32, 3, BLOCK_CAPACITY, BLOCK_ENTRIES>(s),
        (3, false, false) => job.go::<f64, 3, BLOCK_CAPACITY, BLOCK_ENTRIES>(s),
        (_, true, true) => job.go::<f32, 2, SMALL, SE>(s),
        (_, false, true) => job.go::<f64, 2, SMALL, SE>(s),
        (1, true, false) => job.go::<f32, 1, BAR_CAPACITY, BAR_ENTRIES>(s),
        (1, false, false) => job.go::<f64, 1, BAR_CAPACITY, BAR_ENTRIES>(s),
        (_, true, false) => job.go::<f32, 2, SPECIMEN_CAPACITY, SPECIMEN_ENTRIES>(s),
        (_, false, false) => job.go::<f64, 2, SPECIMEN_CAPACITY, SPECIMEN_ENTRIES>(s),
    }
}

/// The error of a particle setup that failed: for a particle the corrected kernels cannot serve
/// (too few neighbours: a singular correction matrix), which one and where, and in a body of
/// another shape that it is cut off from the rest (the key `body.region`).
fn particles_error<T: Real, const D: usize>(lat: &tsph::Lattice<T, D>, e: tsph::Error) -> RunError {
    let tsph::Error::IllConditioned { set, particle } = e else {
        return setup_error("setting up the particles failed", e);
    };
    let at: Vec<String> = lat.position(set, particle).iter().map(|x| format!("{:.6e}", x.f64())).collect();
    let axes = ["x", "y", "z"][..D.min(3)].join(", ");
    let message = if lat.body().is_some() {
        format!(
            "setting up the particles failed: {set} particle {particle} at ({axes}) = ({}) m has too few neighbours in the body for the corrected kernels (its correction matrix is singular even with the largest support): it lies in a piece of the body's region (`body.region`) cut off from the rest or narrower than the lattice resolves; remove that piece from the region, or refine the lattice (`geometry.nx`, ...)",
            at.join(", ")
        )
    } else {
        format!("setting up the particles failed: {e} (at ({axes}) = ({}) m){}", at.join(", "), crate::case::setup::setup_hint(&e))
    };
    RunError::Input(InputError { location: String::new(), message })
}

/// Builds the case's problem, a zeroed workspace (and a FEM one for the consistent mass) and
/// the solver on them, and hands `body` the solver, the problem's `h0` and its lattice.
pub(crate) fn with_solver<T: Real, const D: usize, const N: usize, const E: usize, R>(
    s: &Setup,
    body: impl for<'w> FnOnce(Solver<'w, T, D, N, E>, T, tsph::Lattice<T, D>) -> Result<R, RunError>,
) -> Result<R, RunError> {
    let problem = s.problem::<T, D>().map_err(|e| setup_error("building the problem", e))?;
    let h0 = problem.h0();
    let lat = problem.lattice;
    let mut ws = workspace::<T, D, N, E>()?;
    let consistent = matches!(
        problem.method,
        tsph::Method::TaylorGalerkin { mass: tsph::Mass::Consistent { .. }, .. }
    );
    let mut fem = consistent.then(zeroed::<tsph::FemWorkspace<T, N, E>>).transpose()?;
    let solver = match fem.as_deref_mut() {
        Some(f) => Solver::with_fem(problem, &mut ws, f),
        None => Solver::new(problem, &mut ws),
    }
    .map_err(|e| particles_error(&lat, e))?;
    let mut solver = solver;
    if let Some(a) = &s.assignment {
        solver.assign_materials(|set, i| a.of(set, i)).map_err(|e| setup_error("giving the particles their materials failed", e))?;
    }
    body(solver, h0, lat)
}

/// The case's probes on the lattice.
pub(crate) fn probes_of<T: Real, const D: usize>(s: &Setup, lat: &tsph::Lattice<T, D>, h0: T) -> Result<Vec<Probe<T>>, RunError> {
    s.probes
        .iter()
        .map(|p| {
            let x: [T; D] = core::array::from_fn(|k| T::of(p.x[k]));
            Probe::new(lat, p.field, &x, h0).map_err(|e| setup_error(&format!("probe `{}`", p.name), e))
        })
        .collect()
}


/// The strain probes of the case (`None` for the others): the linear-corrected interpolation of
/// the real particles at the probe's point, or the particle itself at a particle (the rule of
/// [`tsph::Probe`]).
pub(crate) fn strain_probes_of<T: Real, const D: usize>(s: &Setup, lat: &tsph::Lattice<T, D>, h0: T) -> Result<Vec<Option<StrainProbe>>, RunError> {
    use tsph::operator::{interpolation_weights, At, Interpolation};
    s.probes
        .iter()
        .map(|p| {
            let Some(component) = p.strain else { return Ok(None) };
            let (dx, counts) = (lat.spacing(), lat.counts());
            let mut m = [0usize; D];
            let mut on_particle = true;
            for k in 0..D {
                let q = p.x[k] / dx[k].f64();
                let r = (q + 0.5).floor();
                on_particle &= (q - r).abs() <= 1e-6;
                m[k] = (r.max(0.0) as usize).min(counts[k] - 1);
            }
            let weights = if on_particle {
                vec![(lat.linear_index(Set::Real, &m), 1.0)]
            } else {
                let x: [T; D] = core::array::from_fn(|k| T::of(p.x[k]));
                let mut w = heapless::Vec::<(u32, T), { tsph::probe::PROBE_NEIGHBOURS }>::new();
                interpolation_weights(lat, Set::Real, &At::point(x), h0, Interpolation::Linear, &mut w).map_err(|e| setup_error(&format!("probe `{}`", p.name), e))?;
                w.iter().map(|&(j, wj)| (j as usize, wj.f64())).collect()
            };
            Ok(Some(StrainProbe { weights, component }))
        })
        .collect()
}

/// Sets the case's `[initial]` state (with the boundary data at `t = 0`), if it has one.
pub(crate) fn set_initial<T: Real, const D: usize, const N: usize, const E: usize>(s: &Setup, solver: &mut Solver<T, D, N, E>) -> Result<(), RunError> {
    let Some(init) = &s.initial else { return Ok(()) };
    let p = solver.problem();
    let real = init.fields(&p.lattice, &p.boundary);
    let disp = vec![[T::ZERO; D]; real.len()];
    solver.restore(0, &real, &disp).map_err(|e| setup_error("setting the initial state failed", e))
}

/// The case's bar for Newmark (`what` says why a case of another kind is refused).
pub(crate) fn newmark_bar<T: Real>(s: &Setup, what: &'static str) -> Result<tsph::NewmarkBar<T>, RunError> {
    let Geometry::Bar { length, particles } = s.geometry else {
        return Err(setup_error("newmark", tsph::Error::Invalid { what }));
    };
    let m = s.problem::<T, 1>().map_err(|e| setup_error("building the problem", e))?.material;
    Ok(tsph::NewmarkBar {
        length: T::of(length),
        nodes: particles,
        material: m,
        loading: tsph::TimeFunction::Pulse {
            value: T::of(s.v0),
            duration: T::of(s.duration),
        },
        dt: T::of(s.dt),
    })
}
