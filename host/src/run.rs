//! `tsph run`: drive the core over a validated [`Setup`], sample the probes, write the outputs.

use crate::bar;
use crate::checkpoint::Checkpoint;
use crate::case::InputError;
use crate::output::{write_atomic, HistoryWriter};
use crate::setup::{Geometry, Method, Setup, BAR_CAPACITY, BLOCK_CAPACITY, SPECIMEN_CAPACITY};
use crate::specimen;
use std::path::Path;
use std::time::Instant;
use tsph::{Fields, Probe, Real, Set, Solver, Workspace};

pub use crate::error::RunError;
pub(crate) use crate::error::io;
pub use crate::snapshot::Snapshot;
pub use crate::summary::Summary;

/// Operator entries (neighbour pairs) per operator for the bar.
pub const BAR_ENTRIES: usize = 4 * BAR_CAPACITY;
/// Operator entries per operator for the specimen (interior particles have 4 neighbours, edge
/// particles with grown supports up to about 20).
pub const SPECIMEN_ENTRIES: usize = 8 * SPECIMEN_CAPACITY;
/// Operator entries per operator for the 3D block (interior particles have 8 neighbours; edge
/// and corner particles with grown supports more).
pub const BLOCK_ENTRIES: usize = 16 * BLOCK_CAPACITY;

fn setup_error(what: &str, e: tsph::Error) -> RunError {
    RunError::Input(InputError {
        location: String::new(),
        message: format!("{what}: {e}{}", crate::setup::setup_hint(&e)),
    })
}

/// Everything a run produced in memory.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Summary.
    pub summary: Summary,
    /// `(t, samples)` rows.
    pub history: Vec<(f64, Vec<f64>)>,
    /// Real particles at the end (not for Newmark).
    pub last: Option<Snapshot>,
}

/// Checkpointing and restart of a run.
#[derive(Debug, Clone, Default)]
pub struct Control {
    /// Write `DIR/checkpoint.bin` every this many steps.
    pub checkpoint_every: Option<u64>,
    /// The case as loaded (stored in checkpoints so a resumed run is rebuilt from it).
    pub case_file: String,
    /// Case text.
    pub case_text: String,
    /// `--set` overrides.
    pub overrides: Vec<String>,
    /// Continue from this checkpoint.
    pub resume: Option<Checkpoint>,
    /// Replace the outputs of an earlier run in the folder (else such a folder is refused).
    pub force: bool,
    /// Show progress on stderr (see [`crate::progress`]).
    pub progress: bool,
}

/// Runs a validated case and writes its outputs into `out`, replacing those of an earlier run.
pub fn run(s: &Setup, out: &Path) -> Result<Outcome, RunError> {
    run_with(s, out, &Control { force: true, ..Control::default() })
}

/// The `summary.json` written before anything else of a run (or of a resumed piece): whatever
/// happens next, the folder never holds a summary that calls it complete before it is.
fn write_placeholder(s: &Setup, out: &Path, hash: u64) -> Result<(), RunError> {
    let v = serde_json::json!({
        "case": s.name,
        "case_hash": format!("{hash:016x}"),
        "complete": false,
        "failure": "the run has not finished: it is running (it holds tsph.lock) or was killed; `tsph resume DIR` continues it from checkpoint.bin if there is one",
        "missing": ["summary"],
    });
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(&v).map_err(|e| RunError::Io(e.to_string()))?;
    write_atomic(&path, format!("{json}\n").as_bytes()).map_err(io(&path))
}

/// The outputs a complete run of `s` leaves in its folder.
fn expected_outputs(s: &Setup) -> Vec<String> {
    let mut v = vec!["history.csv".to_string()];
    v.extend(s.probes.iter().map(|p| format!("{}.svg", p.name)));
    if matches!(s.geometry, Geometry::Specimen { .. }) {
        v.extend(["fields.csv".to_string(), "evp.svg".into(), "deformed.svg".into(), format!("{}.pvd", s.name)]);
    }
    if matches!(s.geometry, Geometry::Block { .. }) {
        v.extend(["fields.csv".to_string(), "plane.svg".into(), format!("{}.pvd", s.name)]);
    }
    v
}

/// After an output failed to be written: a summary with `complete: false`, the reason, and the
/// outputs missing (the folder was emptied when the run began, so what is there is this run's).
fn write_incomplete(s: &Setup, out: &Path, hash: u64, why: &str) {
    let mut missing: Vec<String> = expected_outputs(s).into_iter().filter(|f| !out.join(f).exists()).collect();
    missing.push("summary".into());
    let v = serde_json::json!({
        "case": s.name,
        "case_hash": format!("{hash:016x}"),
        "complete": false,
        "failure": why,
        "missing": missing,
    });
    if let Ok(json) = serde_json::to_string_pretty(&v) {
        let _ = write_atomic(&out.join("summary.json"), format!("{json}\n").as_bytes());
    }
}

/// Refuses a checkpoint of another run than the one the folder's `summary.json` names.
fn check_resume(out: &Path, k: &Checkpoint) -> Result<(), RunError> {
    let p = out.join("summary.json");
    let bad = |m: String| RunError::Input(InputError { location: p.display().to_string(), message: m });
    let text = std::fs::read_to_string(&p).map_err(|e| bad(format!("cannot read it ({e}): cannot tell which run the folder holds")))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(format!("not valid JSON ({e})")))?;
    let mine = format!("{:016x}", crate::checkpoint::case_hash(&k.case_text, &k.overrides));
    match v.get("case_hash").and_then(|h| h.as_str()) {
        Some(h) if h == mine => Ok(()),
        Some(h) => Err(bad(format!(
            "the folder holds a run of case hash {h} (`{}`), checkpoint.bin one of case hash {mine} (`{}`): it is another run's checkpoint; refusing to resume",
            v.get("case").and_then(|c| c.as_str()).unwrap_or("?"),
            k.case_file
        ))),
        None => Err(bad("it names no case_hash: cannot tell which run the folder holds".into())),
    }
}

/// As [`run`], with checkpoints, restart and the folder rules of [`crate::folder`].
pub fn run_with(s: &Setup, out: &Path, c: &Control) -> Result<Outcome, RunError> {
    let created = !out.exists();
    let lock = crate::folder::Lock::acquire(out)?;
    let hash = crate::checkpoint::case_hash(&c.case_text, &c.overrides);
    match &c.resume {
        Some(k) => {
            check_resume(out, k)?;
            if k.step > s.steps {
                return Err(RunError::Input(InputError {
                    location: crate::checkpoint::FILE.into(),
                    message: format!("checkpoint at step {} is past the case's {} steps", k.step, s.steps),
                }));
            }
            crate::folder::prune(out, &k.vtu)?;
            note!("resuming {} ({}) from step {} of {}", out.display(), s.name, k.step, s.steps);
        }
        None => crate::folder::claim(out, c.force)?,
    }
    write_placeholder(s, out, hash)?;
    // Workspaces sized for the case: the small capacities when it surely fits (crate::alloc).
    let small = crate::alloc::fits_small(s);
    let raw = match (s.method == Method::Newmark, s.precision == "f32", small) {
        (true, true, true) => drive_newmark::<f32, { crate::alloc::SMALL }>(s, out, c),
        (true, false, true) => drive_newmark::<f64, { crate::alloc::SMALL }>(s, out, c),
        (true, true, false) => drive_newmark::<f32, BAR_CAPACITY>(s, out, c),
        (true, false, false) => drive_newmark::<f64, BAR_CAPACITY>(s, out, c),
        (false, ..) => dispatch(s, small, Drive { out, c }),
    };
    let raw = match raw {
        Err(RunError::Input(e)) if c.resume.is_none() => {
            crate::folder::discard(out, lock, created);
            return Err(RunError::Input(e));
        }
        r => r?,
    };
    let o = finish(s, out, raw, hash);
    if let Err(RunError::Io(m)) = &o {
        // An output could not be written: the summary says so and names what is missing.
        write_incomplete(s, out, hash, m);
    }
    drop(lock);
    o
}

/// A zeroed workspace on the heap. Pages the run never touches are never committed.
fn workspace<T: Real, const D: usize, const N: usize, const E: usize>() -> Result<Box<Workspace<T, D, N, E>>, RunError> {
    zeroed()
}

/// A zeroed core storage type on the heap, or an error if the memory is refused (see
/// [`crate::alloc::try_zeroed`]: only for the core's workspaces).
pub(crate) fn zeroed<W: tsph::Zeroable>() -> Result<Box<W>, RunError> {
    crate::alloc::try_zeroed::<W>("the solver's workspace")
}

struct Raw {
    history: Vec<(f64, Vec<f64>)>,
    max_speed: f64,
    steps: u64,
    wall: f64,
    failure: Option<String>,
    interrupted: Option<crate::signals::Signal>,
    last: Option<Snapshot>,
    vtu: Vec<(f64, String)>,
    first_yield: Option<f64>,
    iterations: u32,
    energy: Option<crate::energy::Ledger>,
}

/// What the run loop needs of a method.
trait Stepper {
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
    fn ledger(&self) -> Option<&crate::energy::Ledger> {
        None
    }
}

/// The particle an error names: its set and index.
fn named_particle(e: &tsph::Error) -> Option<(Set, usize)> {
    match *e {
        tsph::Error::NonFiniteState { set, particle, .. } | tsph::Error::YieldExhausted { set, particle, .. } => Some((set, particle)),
        tsph::Error::IllConditioned { set, particle } => Some((set, particle)),
        _ => None,
    }
}

const BAD_STATE: tsph::Error = tsph::Error::Invalid {
    what: "checkpoint state does not match the case",
};

struct SphRun<'w, T: Real, const D: usize, const N: usize, const E: usize> {
    solver: Solver<'w, T, D, N, E>,
    probes: Vec<Probe<T>>,
    /// Per probe: a reaction on a face instead of a point value.
    reactions: Vec<Option<(tsph::Face, bool)>>,
    ledger: crate::energy::Ledger,
}

impl<T: Real, const D: usize, const N: usize, const E: usize> Stepper for SphRun<'_, T, D, N, E> {
    fn step(&mut self) -> Result<(f64, u32), tsph::Error> {
        let r = self.solver.step_with(&crate::par::host_exec())?;
        self.ledger.record(&self.solver);
        Ok((r.max_speed.f64(), r.iterations))
    }
    fn ledger(&self) -> Option<&crate::energy::Ledger> {
        Some(&self.ledger)
    }
    fn steps(&self) -> u64 {
        self.solver.steps()
    }
    fn sample(&self) -> Vec<f64> {
        self.probes
            .iter()
            .zip(self.reactions.iter())
            .map(|(p, r)| match r {
                Some((face, mean)) => crate::faces::reaction_of(&self.solver, *face, *mean),
                None => p.sample(self.solver.real()).f64(),
            })
            .collect()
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
        Some(Snapshot::of(&self.solver))
    }
    fn save(&self) -> Vec<Vec<f64>> {
        let mut f = Vec::with_capacity(10 * self.solver.real().len());
        for x in self.solver.real() {
            f.extend(x.s.iter().chain(x.v.iter()).map(|v| v.f64()));
            f.push(x.evp.f64());
        }
        let d = self.solver.displacement().iter().flat_map(|u| u.iter().map(|v| v.f64())).collect();
        vec![f, d, self.ledger.save()]
    }
    fn restore(&mut self, step: u64, state: &[Vec<f64>]) -> Result<(), tsph::Error> {
        let (f, d, ledger) = match state {
            [f, d] => (f, d, None),
            [f, d, l] => (f, d, Some(crate::energy::Ledger::restore(l).ok_or(BAD_STATE)?)),
            _ => return Err(BAD_STATE),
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
            Some(l) if l.rows.len() as u64 == step + 1 => self.ledger = l,
            Some(_) => return Err(BAD_STATE),
            None => {
                self.ledger = crate::energy::Ledger::default();
                self.ledger.record(&self.solver);
            }
        }
        Ok(())
    }
    fn locate(&self, e: &tsph::Error) -> Option<Vec<f64>> {
        let (set, i) = named_particle(e)?;
        let lat = self.solver.problem().lattice;
        (i < lat.len(set)).then(|| lat.position(set, i).iter().map(|x| x.f64()).collect())
    }
}

struct NewmarkRun<'w, T: Real, const N: usize> {
    nm: tsph::Newmark<'w, T, N>,
    probes: Vec<(tsph::Field, T)>,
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
trait Tiered {
    /// What it returns.
    type Out;
    /// Runs it with the scalar type `T`, dimension `D` and capacities `N`, `E`.
    fn go<T: Real, const D: usize, const N: usize, const E: usize>(self, s: &Setup) -> Result<Self::Out, RunError>;
}

/// Calls `job` with the workspace tier of an SPH case: its scalar type and dimension, and the
/// small capacities of [`crate::alloc`] if `small`, else those of its kind.
fn dispatch<J: Tiered>(s: &Setup, small: bool, job: J) -> Result<J::Out, RunError> {
    use crate::alloc::{SMALL, SMALL_ENTRIES as SE};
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

/// Builds the case's problem, a zeroed workspace (and a FEM one for the consistent mass) and
/// the solver on them, and hands `body` the solver, the problem's `h0` and its lattice.
fn with_solver<T: Real, const D: usize, const N: usize, const E: usize, R>(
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
    .map_err(|e| setup_error("setting up the particles failed", e))?;
    body(solver, h0, lat)
}

/// The case's probes on the lattice.
fn probes_of<T: Real, const D: usize>(s: &Setup, lat: &tsph::Lattice<T, D>, h0: T) -> Result<Vec<Probe<T>>, RunError> {
    s.probes
        .iter()
        .map(|p| {
            let x: [T; D] = core::array::from_fn(|k| T::of(p.x[k]));
            Probe::new(lat, p.field, &x, h0).map_err(|e| setup_error(&format!("probe `{}`", p.name), e))
        })
        .collect()
}

/// A run of an SPH case (TSPH or Taylor-Galerkin) into `out`.
struct Drive<'a> {
    out: &'a Path,
    c: &'a Control,
}

impl Tiered for Drive<'_> {
    type Out = Raw;
    fn go<T: Real, const D: usize, const N: usize, const E: usize>(self, s: &Setup) -> Result<Raw, RunError> {
        with_solver::<T, D, N, E, _>(s, |mut solver, h0, lat| {
            set_initial(s, &mut solver)?;
            let probes = probes_of(s, &lat, h0)?;
            let mut ledger = crate::energy::Ledger::default();
            ledger.record(&solver);
            let reactions = s.probes.iter().map(|p| p.reaction).collect();
            run_loop(s, self.out, &mut SphRun { solver, probes, reactions, ledger }, true, self.c)
        })
    }
}

/// Sets the case's `[initial]` state (with the boundary data at `t = 0`), if it has one.
fn set_initial<T: Real, const D: usize, const N: usize, const E: usize>(s: &Setup, solver: &mut Solver<T, D, N, E>) -> Result<(), RunError> {
    let Some(init) = &s.initial else { return Ok(()) };
    let p = solver.problem();
    let real = init.fields(&p.lattice, &p.boundary);
    let disp = vec![[T::ZERO; D]; real.len()];
    solver.restore(0, &real, &disp).map_err(|e| setup_error("setting the initial state failed", e))
}

/// The case's bar for Newmark (`what` says why a case of another kind is refused).
fn newmark_bar<T: Real>(s: &Setup, what: &'static str) -> Result<tsph::NewmarkBar<T>, RunError> {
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

fn drive_newmark<T: Real, const N: usize>(s: &Setup, out: &Path, c: &Control) -> Result<Raw, RunError> {
    let bar = newmark_bar::<T>(s, "Newmark runs the bar only")?;
    let mut ws = zeroed::<tsph::NewmarkWorkspace<T, N>>()?;
    let nm = tsph::Newmark::new(bar, &mut ws).map_err(|e| setup_error("setting up Newmark failed", e))?;
    let probes = s.probes.iter().map(|p| (p.field, T::of(p.x[0]))).collect();
    run_loop(s, out, &mut NewmarkRun { nm, probes }, false, c)
}

fn run_loop(s: &Setup, out: &Path, run: &mut dyn Stepper, snapshots: bool, c: &Control) -> Result<Raw, RunError> {
    let names: Vec<&str> = s.probes.iter().map(|p| p.name.as_str()).collect();
    let path = out.join("history.csv");
    let mut writer = HistoryWriter::create(&path, &names).map_err(io(&path))?;
    let mut history = crate::alloc::history(s.steps)?;
    let mut max_speed = run.speed_now();
    let mut first_yield = None;
    let mut iterations = 0u32;
    let mut vtu = Vec::new();
    let every = c.resume.as_ref().map(|k| k.every).or(c.checkpoint_every).filter(|&n| n > 0);
    // A test hook that simulates `kill -9` after a given step: abort, no cleanup, no flush.
    let abort_after: Option<u64> = std::env::var("TSPH_TEST_ABORT_AFTER_STEP").ok().and_then(|v| v.parse().ok());
    let mut wall_before = 0.0;
    if let Some(k) = &c.resume {
        run.restore(k.step, &k.state).map_err(|e| {
            RunError::Input(InputError {
                location: crate::checkpoint::FILE.into(),
                message: format!("checkpoint does not fit the case: {e}"),
            })
        })?;
        for (t, row) in &k.rows {
            if row.len() != names.len() {
                return Err(RunError::Input(InputError {
                    location: crate::checkpoint::FILE.into(),
                    message: "checkpoint rows do not match the case's probes".into(),
                }));
            }
            writer.row(*t, row).map_err(io(&path))?;
        }
        history = k.rows.clone();
        max_speed = k.max_speed;
        wall_before = k.wall;
        first_yield = k.first_yield;
        iterations = k.iterations;
        vtu = k.vtu.clone();
    }
    let record = |run: &dyn Stepper, history: &mut Vec<(f64, Vec<f64>)>, writer: &mut HistoryWriter| -> Result<(), RunError> {
        let t = run.steps() as f64 * s.dt;
        let row = run.sample();
        writer.row(t, &row).map_err(io(&path))?;
        crate::alloc::push_row(history, (t, row))
    };
    if snapshots {
        std::fs::create_dir_all(out.join("vtu")).map_err(io(out))?;
    }
    let snap = |run: &dyn Stepper, vtu: &mut Vec<(f64, String)>| -> Result<(), RunError> {
        if let Some(sn) = run.snapshot() {
            let name = vtu_name(s, run.steps());
            let p = out.join(&name);
            let bytes = crate::vtu::bytes(s, &sn);
            write_atomic(&p, &bytes).map_err(io(&p))?;
            vtu.push((sn.t, name));
        }
        Ok(())
    };
    let save = |run: &dyn Stepper,
                history: &[(f64, Vec<f64>)],
                max_speed: f64,
                first_yield: Option<f64>,
                iterations: u32,
                wall: f64,
                vtu: &[(f64, String)]|
     -> Result<(), RunError> {
        let k = Checkpoint {
            case_file: c.case_file.clone(),
            case_text: c.case_text.clone(),
            overrides: c.overrides.clone(),
            every: every.unwrap_or(0),
            step: run.steps(),
            rows: history.to_vec(),
            checksum: checksum_of(history),
            max_speed,
            first_yield,
            iterations,
            wall,
            vtu: vtu.to_vec(),
            state: run.save(),
        };
        let p = out.join(crate::checkpoint::FILE);
        write_atomic(&p, &k.encode()).map_err(io(&p))
    };
    if c.resume.is_none() {
        record(run, &mut history, &mut writer)?;
        if snapshots {
            snap(run, &mut vtu)?;
        }
        // A first checkpoint at step 0, so that a run killed early resumes too.
        if every.is_some() {
            save(run, &history, max_speed, first_yield, iterations, 0.0, &vtu)?;
        }
    }
    let start = Instant::now();
    let mut failure = None;
    let mut interrupted = None;
    let first = run.steps();
    let mut progress = crate::progress::Progress::new(s.steps, first, s.dt, !c.progress);
    for _ in first..s.steps {
        match run.step() {
            Ok((speed, it)) => {
                // The step's state is finite (the core checks it); a speed beyond the loads'
                // bound ends the run after this row (crate::guard).
                let blown = crate::guard::check_speed(s, speed, run.steps());
                if speed.is_finite() {
                    max_speed = max_speed.max(speed);
                }
                iterations = iterations.max(it);
                record(run, &mut history, &mut writer)?;
                if let Err(why) = blown {
                    failure = Some(why);
                    break;
                }
                if first_yield.is_none() && run.yielded() {
                    first_yield = Some(run.steps() as f64 * s.dt);
                }
                let n = run.steps();
                if snapshots && (n.is_multiple_of(s.vtu_every) || n == s.steps) {
                    snap(run, &mut vtu)?;
                }
                if let Some(e) = every {
                    if n.is_multiple_of(e) && n < s.steps {
                        save(run, &history, max_speed, first_yield, iterations, wall_before + start.elapsed().as_secs_f64(), &vtu)?;
                    }
                }
                if abort_after == Some(n) {
                    std::process::abort();
                }
                if let Some(p) = progress.as_mut() {
                    p.step(n);
                }
                if n < s.steps {
                    if let Some(sig) = crate::signals::pending() {
                        save(run, &history, max_speed, first_yield, iterations, wall_before + start.elapsed().as_secs_f64(), &vtu)?;
                        interrupted = Some(sig);
                        break;
                    }
                }
            }
            Err(e) => {
                let at = match run.locate(&e).as_deref() {
                    Some([x]) => format!(", at x = {x:.6e} m"),
                    Some([x, y]) => format!(", at (x, y) = ({x:.6e}, {y:.6e}) m"),
                    Some([x, y, z]) => format!(", at (x, y, z) = ({x:.6e}, {y:.6e}, {z:.6e}) m"),
                    _ => String::new(),
                };
                failure = Some(format!(
                    "{e}{at} (t = {:.6e} s); the last good step is {}",
                    (run.steps() + 1) as f64 * s.dt,
                    run.steps()
                ));
                break;
            }
        }
    }
    drop(progress);
    let wall = wall_before + start.elapsed().as_secs_f64();
    writer.finish().map_err(io(&path))?;
    Ok(Raw {
        history,
        max_speed,
        steps: run.steps(),
        wall,
        failure,
        interrupted,
        last: run.snapshot(),
        vtu,
        first_yield,
        iterations,
        energy: run.ledger().cloned(),
    })
}

fn checksum_of(rows: &[(f64, Vec<f64>)]) -> u64 {
    crate::checkpoint::rows_checksum(rows)
}

fn finish(s: &Setup, out: &Path, r: Raw, hash: u64) -> Result<Outcome, RunError> {
    let (metrics, plots) = bar::analyse(s, &r.history);
    for (name, plot) in plots {
        let path = out.join(name);
        write_atomic(&path, plot.to_svg().as_bytes()).map_err(io(&path))?;
    }
    let errors = metrics.iter().map(|(k, m)| (k.clone(), m.metrics.l1)).collect();
    // After a failure the state is that of an incomplete step: field outputs are not written.
    // After an interrupt it is that of the last step taken: they are (the resumed run replaces
    // them).
    let band = match s.geometry {
        Geometry::Specimen { .. } if r.failure.is_none() => match &r.last {
            Some(last) => Some(specimen::finish(s, out, last, &r.vtu, r.first_yield)?),
            None => None,
        },
        Geometry::Bar { .. } if r.failure.is_none() => {
            if let Some(last) = &r.last {
                specimen::finish_bar(s, out, last, &r.vtu)?;
            }
            None
        }
        Geometry::Block { .. } if r.failure.is_none() => {
            if let Some(last) = &r.last {
                crate::block::finish(s, out, last, &r.vtu)?;
            }
            None
        }
        _ => None,
    };
    let mut vtu = r.vtu.clone();
    let snapshots = matches!(s.geometry, Geometry::Specimen { .. } | Geometry::Block { .. });
    if r.failure.is_some() && snapshots && !vtu.iter().any(|(_, n)| *n == vtu_name(s, r.steps)) {
        // The solver's state is that of the failed step: the last good one is computed again
        // (runs are deterministic: the same steps give the same bits) and written as a snapshot.
        note!("writing the last good state (step {}): replaying the run up to it", r.steps);
        if let Some(sn) = replay(s, r.steps)? {
            let name = vtu_name(s, r.steps);
            let p = out.join(&name);
            let bytes = crate::vtu::bytes(s, &sn);
            write_atomic(&p, &bytes).map_err(io(&p))?;
            vtu.push((sn.t, name));
        }
    }
    if r.failure.is_some() && !vtu.is_empty() {
        crate::vtu::write_pvd(s, out, &vtu)?;
    }
    if let Some(e) = &r.energy {
        let path = out.join("energy.csv");
        write_atomic(&path, e.csv().as_bytes()).map_err(io(&path))?;
    }
    let (n_real, n_virtual) = s.geometry.counts_for(&s.method);
    let mut missing = Vec::new();
    let mut failure = r.failure.clone();
    if r.failure.is_some() {
        if matches!(s.geometry, Geometry::Specimen { .. }) {
            missing.extend(["fields.csv", "evp.svg", "deformed.svg"].map(String::from));
        }
        if matches!(s.geometry, Geometry::Block { .. }) {
            missing.extend(["fields.csv", "plane.svg"].map(String::from));
        }
        missing.push(format!("history.csv after step {}", r.steps));
    }
    if let Some(sig) = r.interrupted {
        missing.push(format!("history.csv after step {}", r.steps));
        failure = Some(format!(
            "interrupted by {} at step {} of {}; `tsph resume {}` continues it",
            sig.name(),
            r.steps,
            s.steps,
            out.display()
        ));
    }
    let checksum = checksum_of(&r.history);
    let summary = Summary {
        case: s.name.clone(),
        case_hash: format!("{hash:016x}"),
        kind: s.geometry.kind().into(),
        method: s.method.name().into(),
        jacobi_iterations_max: (r.iterations > 0).then_some(r.iterations),
        precision: s.precision.clone(),
        steps: r.steps,
        dt: s.dt,
        end_time: r.steps as f64 * s.dt,
        n_real,
        n_virtual,
        h_over_dx: s.kernel.h_over_dx,
        courant: s.material.wave_speed(s.geometry.dim()) * s.dt / s.geometry.min_spacing(),
        wall_seconds: r.wall,
        max_speed: r.max_speed,
        checksum: format!("{checksum:016x}"),
        errors,
        metrics,
        first_yield_time: r.first_yield,
        energy_balance_error: r.energy.as_ref().and_then(|e| e.balance_error()),
        energy_balance_exceeded: r.energy.as_ref().and_then(|e| e.balance_error()).is_some_and(|e| e > crate::energy::BALANCE_LIMIT),
        band,
        complete: failure.is_none(),
        failure: failure.clone(),
        missing,
    };
    if summary.energy_balance_exceeded {
        eprintln!(
            "warning: {}: energy balance error {:.3} exceeds {} (kinetic + elastic + dissipated differs from the work done on the faces; see energy.csv)",
            summary.case,
            summary.energy_balance_error.unwrap_or(0.0),
            crate::energy::BALANCE_LIMIT
        );
    }
    let mut summary = summary;
    let r = Raw { failure: crate::guard::seal(&mut summary).or(r.failure), ..r };
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(&summary).map_err(|e| RunError::Io(e.to_string()))?;
    write_atomic(&path, format!("{json}\n").as_bytes()).map_err(io(&path))?;
    if let (Some(sig), Some(f)) = (r.interrupted, failure) {
        return Err(RunError::Interrupted(sig, f));
    }
    if let Some(f) = r.failure {
        return Err(RunError::Numerical(format!(
            "numerical failure: {f}; outputs up to step {} are in {}",
            r.steps,
            out.display()
        )));
    }
    Ok(Outcome {
        summary,
        history: r.history,
        last: r.last,
    })
}

/// The file name of the VTU snapshot at `step`, relative to the output folder.
fn vtu_name(s: &Setup, step: u64) -> String {
    format!("vtu/{}_{:06}.vtu", s.name, step)
}

/// The real particles after `steps` steps of a validated SPH case, computed again from the
/// start (for the last good state of a failed run); `None` for Newmark.
fn replay(s: &Setup, steps: u64) -> Result<Option<Snapshot>, RunError> {
    struct Replay(u64);
    impl Tiered for Replay {
        type Out = Option<Snapshot>;
        fn go<T: Real, const D: usize, const N: usize, const E: usize>(self, s: &Setup) -> Result<Self::Out, RunError> {
            with_solver::<T, D, N, E, _>(s, |mut solver, _, _| {
                // From the same start as the run: its `[initial]` state, if any.
                set_initial(s, &mut solver)?;
                for _ in 0..self.0 {
                    solver
                        .step_with(&crate::par::host_exec())
                        .map_err(|e| RunError::Numerical(format!("replaying the run: {e}")))?;
                }
                Ok(Some(Snapshot::of(&solver)))
            })
        }
    }
    if s.method == Method::Newmark {
        return Ok(None);
    }
    dispatch(s, crate::alloc::fits_small(s), Replay(steps))
}

/// For `tsph check`: sets a validated case up (as a run does, so the core's own refusals show)
/// and times a few steps (at most 200, or about half a second). Returns the solver's memory in
/// bytes (0 for Newmark), the seconds per step, and the steps timed.
pub fn estimate(s: &Setup) -> Result<(usize, f64, u64), RunError> {
    const BUDGET: f64 = 0.5;
    const MAX: u64 = 200;
    struct Estimate;
    impl Tiered for Estimate {
        type Out = (usize, f64, u64);
        fn go<T: Real, const D: usize, const N: usize, const E: usize>(self, s: &Setup) -> Result<Self::Out, RunError> {
            with_solver::<T, D, N, E, _>(s, |mut solver, h0, lat| {
                probes_of(s, &lat, h0)?;
                let t0 = Instant::now();
                let mut n = 0;
                while n < s.steps.min(MAX) && t0.elapsed().as_secs_f64() < BUDGET {
                    if solver.step_with(&crate::par::host_exec()).is_err() {
                        break;
                    }
                    n += 1;
                }
                Ok((solver.used_bytes(), t0.elapsed().as_secs_f64() / n.max(1) as f64, n))
            })
        }
    }
    if s.method == Method::Newmark {
        let bar = newmark_bar::<f64>(s, "Newmark runs the bar only")?;
        let mut ws = zeroed::<tsph::NewmarkWorkspace<f64, BAR_CAPACITY>>()?;
        let mut nm = tsph::Newmark::new(bar, &mut ws).map_err(|e| setup_error("setting up Newmark failed", e))?;
        let t0 = Instant::now();
        let mut n = 0;
        while n < s.steps.min(MAX) && t0.elapsed().as_secs_f64() < BUDGET {
            if nm.step().is_err() {
                break;
            }
            n += 1;
        }
        return Ok((0, t0.elapsed().as_secs_f64() / n.max(1) as f64, n));
    }
    // The bar and the specimen at the capacities of their kind; the 3D runs at their own tiers
    // (no further instances of the solver).
    dispatch(s, s.geometry.dim() == 3 && crate::alloc::fits_small(s), Estimate)
}

/// Runs at most `max_steps` steps of a validated case without writing anything, and checks that
/// every unknown stays finite: for fuzzing and property tests. Returns the largest speed.
pub fn smoke(s: &Setup, max_steps: u64) -> Result<f64, RunError> {
    struct Smoke(u64);
    impl Tiered for Smoke {
        type Out = f64;
        fn go<T: Real, const D: usize, const N: usize, const E: usize>(self, s: &Setup) -> Result<f64, RunError> {
            with_solver::<T, D, N, E, _>(s, |mut solver, _, _| {
                set_initial(s, &mut solver)?;
                let mut vmax = 0.0_f64;
                for _ in 0..s.steps.min(self.0) {
                    let r = solver.step().map_err(|e| RunError::Numerical(e.to_string()))?;
                    crate::guard::check_speed(s, r.max_speed.f64(), solver.steps()).map_err(RunError::Numerical)?;
                    vmax = vmax.max(r.max_speed.f64());
                    let ok = solver
                        .real()
                        .iter()
                        .all(|f| f.s.iter().chain(f.v.iter()).all(|x| x.r_finite()) && f.evp.r_finite());
                    if !ok || !vmax.is_finite() {
                        return Err(RunError::Numerical("non-finite state not caught by the core".into()));
                    }
                }
                Ok(vmax)
            })
        }
    }
    if s.method == Method::Newmark {
        let bar = newmark_bar::<f64>(s, "bar only")?;
        let mut ws = zeroed::<tsph::NewmarkWorkspace<f64, BAR_CAPACITY>>()?;
        let mut nm = tsph::Newmark::new(bar, &mut ws).map_err(|e| setup_error("newmark", e))?;
        let mut vmax = 0.0_f64;
        for _ in 0..s.steps.min(max_steps) {
            let v = nm.step().map_err(|e| RunError::Numerical(e.to_string()))?;
            crate::guard::check_speed(s, v, nm.steps()).map_err(RunError::Numerical)?;
            vmax = vmax.max(v);
        }
        return Ok(vmax);
    }
    dispatch(s, crate::alloc::fits_small(s), Smoke(max_steps))
}
