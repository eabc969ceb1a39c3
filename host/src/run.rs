//! `tsph run`: drive the core over a validated [`Setup`], sample the probes, write the outputs.

use crate::bar::{self, ProbeMetrics};
use crate::case::InputError;
use crate::output::{write_atomic, HistoryWriter};
use crate::setup::{Geometry, Setup, BAR_CAPACITY, SPECIMEN_CAPACITY};
use crate::specimen::{self, BandReport};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;
use tsph::{Fields, Probe, Real, Set, Solver, Workspace};

/// Operator entries (neighbour pairs) per operator for the bar.
pub const BAR_ENTRIES: usize = 4 * BAR_CAPACITY;
/// Operator entries per operator for the specimen (interior particles have 4 neighbours, edge
/// particles with grown supports up to about 20).
pub const SPECIMEN_ENTRIES: usize = 8 * SPECIMEN_CAPACITY;

/// How a run failed.
#[derive(Debug)]
pub enum RunError {
    /// Bad input (exit code 2).
    Input(InputError),
    /// The computation failed (exit code 1); outputs up to the last good step are written.
    Numerical(String),
    /// An output could not be written (exit code 1).
    Io(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Input(e) => write!(f, "{e}"),
            RunError::Numerical(m) | RunError::Io(m) => write!(f, "{m}"),
        }
    }
}

impl From<InputError> for RunError {
    fn from(e: InputError) -> Self {
        RunError::Input(e)
    }
}

pub(crate) fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(format!("cannot write {}: {e}", path.display()))
}

fn setup_error(what: &str, e: tsph::Error) -> RunError {
    RunError::Input(InputError {
        location: String::new(),
        message: format!("{what}: {e}"),
    })
}

/// A finished (or failed) run's figures, as written to `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Case name.
    pub case: String,
    /// Case kind.
    pub kind: String,
    /// Method.
    pub method: String,
    /// Scalar type.
    pub precision: String,
    /// Steps taken.
    pub steps: u64,
    /// Time step [s].
    pub dt: f64,
    /// Time reached [s].
    pub end_time: f64,
    /// Real particles.
    pub n_real: usize,
    /// Virtual particles.
    pub n_virtual: usize,
    /// Smoothing length over spacing.
    pub h_over_dx: f64,
    /// Courant number `c dt / dx` of the fastest wave.
    pub courant: f64,
    /// Wall-clock seconds of the time loop.
    pub wall_seconds: f64,
    /// Largest `|v|` over all particles and steps [m/s].
    pub max_speed: f64,
    /// History checksum (FNV-1a 64, 16 hex digits).
    pub checksum: String,
    /// L1 error of each probe that has an analytical solution.
    pub errors: BTreeMap<String, f64>,
    /// All error figures of those probes.
    pub metrics: BTreeMap<String, ProbeMetrics>,
    /// Time of the first viscoplastic flow at a real particle [s], if any.
    pub first_yield_time: Option<f64>,
    /// Shear band figures (specimen).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub band: Option<BandReport>,
    /// `true` if the run reached its end time.
    pub complete: bool,
    /// Why it stopped early.
    pub failure: Option<String>,
}

/// The state of the real particles at one time, in f64.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Time [s].
    pub t: f64,
    /// Real particles per axis (1 for unused axes).
    pub dims: [usize; 2],
    /// Reference positions [m].
    pub reference: Vec<[f64; 2]>,
    /// Displacements [m].
    pub disp: Vec<[f64; 2]>,
    /// Unknowns.
    pub fields: Vec<Fields<f64>>,
}

impl Snapshot {
    fn of<T: Real, const D: usize, const N: usize, const E: usize>(s: &Solver<T, D, N, E>) -> Self {
        let lat = s.problem().lattice;
        let c = lat.counts();
        let dims = [c[0], if D > 1 { c[1] } else { 1 }];
        let reference = (0..lat.len(Set::Real))
            .map(|i| {
                let x = lat.position(Set::Real, i);
                [x[0].f64(), if D > 1 { x[1].f64() } else { 0.0 }]
            })
            .collect();
        let disp = s
            .displacement()
            .iter()
            .map(|u| [u[0].f64(), if D > 1 { u[1].f64() } else { 0.0 }])
            .collect();
        let fields = s
            .real()
            .iter()
            .map(|f| Fields {
                s: f.s.map(|x| x.f64()),
                v: f.v.map(|x| x.f64()),
                evp: f.evp.f64(),
            })
            .collect();
        Snapshot {
            t: s.steps() as f64 * s.problem().dt.f64(),
            dims,
            reference,
            disp,
            fields,
        }
    }
}

/// Everything a run produced in memory.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Summary.
    pub summary: Summary,
    /// `(t, samples)` rows.
    pub history: Vec<(f64, Vec<f64>)>,
    /// Real particles at the end.
    pub last: Snapshot,
}

/// Runs a validated case and writes its outputs into `out`.
pub fn run(s: &Setup, out: &Path) -> Result<Outcome, RunError> {
    std::fs::create_dir_all(out).map_err(io(out))?;
    let raw = match (s.geometry.dim(), s.precision == "f32") {
        (1, true) => drive::<f32, 1, BAR_CAPACITY, BAR_ENTRIES>(s, out),
        (1, false) => drive::<f64, 1, BAR_CAPACITY, BAR_ENTRIES>(s, out),
        (_, true) => drive::<f32, 2, SPECIMEN_CAPACITY, SPECIMEN_ENTRIES>(s, out),
        (_, false) => drive::<f64, 2, SPECIMEN_CAPACITY, SPECIMEN_ENTRIES>(s, out),
    }?;
    finish(s, out, raw)
}

/// A zeroed workspace on the heap. Pages the run never touches are never committed.
fn workspace<T: Real, const D: usize, const N: usize, const E: usize>() -> Box<Workspace<T, D, N, E>> {
    let b = Box::<Workspace<T, D, N, E>>::new_zeroed();
    // SAFETY: `Workspace` holds only integers and floats (documented in the core): the all-zero
    // bit pattern is a valid, empty workspace.
    unsafe { b.assume_init() }
}

struct Raw {
    history: Vec<(f64, Vec<f64>)>,
    checksum: u64,
    max_speed: f64,
    steps: u64,
    wall: f64,
    failure: Option<String>,
    last: Snapshot,
    vtu: Vec<(f64, String)>,
    first_yield: Option<f64>,
}

fn drive<T: Real, const D: usize, const N: usize, const E: usize>(s: &Setup, out: &Path) -> Result<Raw, RunError> {
    let problem = s.problem::<T, D>().map_err(|e| setup_error("building the problem", e))?;
    let h0 = problem.h0();
    let lat = problem.lattice;
    let mut ws = workspace::<T, D, N, E>();
    let mut solver =
        Solver::new(problem, &mut ws).map_err(|e| setup_error("setting up the particles failed", e))?;
    let probes: Vec<Probe<T>> = s
        .probes
        .iter()
        .map(|p| {
            let x: [T; D] = core::array::from_fn(|k| T::of(p.x[k]));
            Probe::new(&lat, p.field, &x, h0).map_err(|e| setup_error(&format!("probe `{}`", p.name), e))
        })
        .collect::<Result<_, _>>()?;
    let names: Vec<&str> = s.probes.iter().map(|p| p.name.as_str()).collect();
    let path = out.join("history.csv");
    let mut writer = HistoryWriter::create(&path, &names).map_err(io(&path))?;
    let mut checksum = tsph::Checksum::new();
    let mut history = Vec::with_capacity(s.steps as usize + 1);
    let speed = |f: &Fields<T>| {
        let mut v = 0.0;
        for k in 0..D {
            v += f.v[k].f64() * f.v[k].f64();
        }
        v.sqrt()
    };
    let mut max_speed = solver.real().iter().map(speed).fold(0.0, f64::max);
    let mut record = |solver: &Solver<T, D, N, E>,
                      history: &mut Vec<(f64, Vec<f64>)>,
                      writer: &mut HistoryWriter|
     -> Result<(), RunError> {
        let t = solver.steps() as f64 * s.dt;
        let row: Vec<f64> = probes.iter().map(|p| p.sample(solver.real()).f64()).collect();
        for &x in &row {
            checksum.push(x);
        }
        writer.row(t, &row).map_err(io(&path))?;
        history.push((t, row));
        Ok(())
    };
    let mut vtu = Vec::new();
    let snapshots = D == 2;
    if snapshots {
        std::fs::create_dir_all(out.join("vtu")).map_err(io(out))?;
    }
    let snap = |solver: &Solver<T, D, N, E>, vtu: &mut Vec<(f64, String)>| -> Result<(), RunError> {
        let sn = Snapshot::of(solver);
        let name = format!("vtu/{}_{:06}.vtu", s.name, solver.steps());
        let p = out.join(&name);
        write_atomic(&p, specimen::vtu(&sn).as_bytes()).map_err(io(&p))?;
        vtu.push((sn.t, name));
        Ok(())
    };
    record(&solver, &mut history, &mut writer)?;
    if snapshots {
        snap(&solver, &mut vtu)?;
    }
    let start = Instant::now();
    let mut failure = None;
    let mut first_yield = None;
    for _ in 0..s.steps {
        match solver.step() {
            Ok(rep) => {
                max_speed = max_speed.max(rep.max_speed.f64());
                record(&solver, &mut history, &mut writer)?;
                if first_yield.is_none() && solver.real().iter().any(|f| f.evp > T::ZERO) {
                    first_yield = Some(solver.steps() as f64 * s.dt);
                }
                let n = solver.steps();
                if snapshots && (n % s.vtu_every == 0 || n == s.steps) {
                    snap(&solver, &mut vtu)?;
                }
            }
            Err(e) => {
                failure = Some(format!(
                    "{e} (t = {:.6e} s); the last good step is {}",
                    (solver.steps() + 1) as f64 * s.dt,
                    solver.steps()
                ));
                break;
            }
        }
    }
    let wall = start.elapsed().as_secs_f64();
    writer.finish().map_err(io(&path))?;
    let last = Snapshot::of(&solver);
    Ok(Raw {
        history,
        checksum: checksum.value(),
        max_speed,
        steps: solver.steps(),
        wall,
        failure,
        last,
        vtu,
        first_yield,
    })
}

fn finish(s: &Setup, out: &Path, r: Raw) -> Result<Outcome, RunError> {
    let (metrics, plots) = bar::analyse(s, &r.history);
    for (name, plot) in plots {
        let path = out.join(name);
        write_atomic(&path, plot.to_svg().as_bytes()).map_err(io(&path))?;
    }
    let errors = metrics.iter().map(|(k, m)| (k.clone(), m.metrics.l1)).collect();
    // After a failure the state is that of an incomplete step: field outputs are not written.
    let band = match s.geometry {
        Geometry::Specimen { .. } if r.failure.is_none() => Some(specimen::finish(s, out, &r.last, &r.vtu, r.first_yield)?),
        _ => None,
    };
    if r.failure.is_some() && !r.vtu.is_empty() {
        specimen::write_pvd(s, out, &r.vtu)?;
    }
    let (n_real, n_virtual) = s.geometry.counts();
    let summary = Summary {
        case: s.name.clone(),
        kind: s.geometry.kind().into(),
        method: "tsph".into(),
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
        checksum: format!("{:016x}", r.checksum),
        errors,
        metrics,
        first_yield_time: r.first_yield,
        band,
        complete: r.failure.is_none(),
        failure: r.failure.clone(),
    };
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(&summary).map_err(|e| RunError::Io(e.to_string()))?;
    write_atomic(&path, format!("{json}\n").as_bytes()).map_err(io(&path))?;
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
