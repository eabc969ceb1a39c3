//! `tsph run`: validate a case, drive the core, sample the probes, write the outputs.

use crate::analytic::{ElasticBar, PerzynaN0Wall};
use crate::case::{InputError, Loaded};
use crate::metrics::{compare, Metrics};
use crate::output::{write_atomic, HistoryWriter};
use crate::svg::{Plot, Series};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tsph::{
    Boundary, Error as CoreError, Face, Field, Gradient, Interpolation, Kernel, Lattice, Material,
    Model, Perzyna, Probe, Problem, Real, Solver, TimeFunction, Workspace,
};

/// Largest real-particle count of a 1D bar this host can hold.
pub const BAR_CAPACITY: usize = 1 << 20;
/// Operator entries (neighbour pairs) per operator for the bar.
pub const BAR_ENTRIES: usize = 4 * BAR_CAPACITY;
/// Most steps one run may take.
pub const MAX_STEPS: f64 = 1e8;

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

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(format!("cannot write {}: {e}", path.display()))
}

/// A probe as resolved from the case: name, field and reference position.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeSpec {
    /// Column name.
    pub name: String,
    /// Field.
    pub field: Field,
    /// Reference position [m].
    pub x: f64,
}

/// Which analytical reference a probe has.
#[derive(Debug, Clone, Copy)]
pub enum Reference {
    /// Elastic bar (d'Alembert).
    Elastic(ElasticBar),
    /// Eq. 38, with the end of its window.
    Eq38(PerzynaN0Wall, f64),
}

impl Reference {
    fn describe(&self) -> &'static str {
        match self {
            Reference::Elastic(_) => "elastic bar, exact (d'Alembert with reflections)",
            Reference::Eq38(..) => "eq. 38 (Perzyna N = 0, stress at the fixed end)",
        }
    }
}

/// A reference solution as a function of time.
pub type RefFn = Box<dyn Fn(f64) -> f64>;

/// A validated bar case, ready to run.
#[derive(Debug, Clone)]
pub struct BarSetup {
    /// Case name.
    pub name: String,
    /// `f64` or `f32`.
    pub precision: String,
    /// Length [m].
    pub length: f64,
    /// Real particles.
    pub particles: usize,
    /// Material in f64.
    pub material: Material<f64>,
    /// Imposed velocity [m/s].
    pub v0: f64,
    /// Pulse duration [s].
    pub duration: f64,
    /// Time step [s].
    pub dt: f64,
    /// Steps to take.
    pub steps: u64,
    /// Kernel.
    pub kernel: Kernel<f64>,
    /// Probes.
    pub probes: Vec<ProbeSpec>,
}

fn parse_field(name: &str, d: usize) -> Option<Field> {
    let f = match name {
        "sigma" | "sxx" | "stress" => Field::Stress(0),
        "syy" => Field::Stress(1),
        "szz" => Field::Stress(2),
        "sxy" => Field::Stress(3),
        "v" | "vx" | "velocity" => Field::Velocity(0),
        "vy" => Field::Velocity(1),
        "evp" => Field::Evp,
        _ => return None,
    };
    let ok = match f {
        Field::Stress(c) => (c as usize) < tsph::state::stress_count(d),
        Field::Velocity(c) => (c as usize) < d,
        Field::Evp => true,
    };
    ok.then_some(f)
}

/// Maps a core parameter name to its case-file key.
fn key_of(name: &str) -> (&'static str, &'static str) {
    match name {
        "density" => ("material", "density"),
        "young" => ("material", "young"),
        "poisson" => ("material", "poisson"),
        "yield_stress" => ("material", "yield_stress"),
        "hardening" => ("material", "hardening"),
        "fluidity" => ("material", "fluidity"),
        "exponent" => ("material", "exponent"),
        "residual_yield" => ("material", "residual_yield"),
        "dt" => ("time", "dt"),
        "h_over_dx" => ("kernel", "h_over_dx"),
        "loading.velocity" => ("loading", "velocity"),
        "loading.duration" => ("loading", "duration"),
        "particles" => ("geometry", "particles"),
        "extent" => ("geometry", "length"),
        _ => ("", ""),
    }
}

/// Turns a core error raised while setting up into an input error at the right key.
fn core_input_error(l: &Loaded, e: CoreError) -> InputError {
    match e {
        CoreError::OutOfRange { name, requirement } => {
            let (s, k) = key_of(name);
            l.error_at(s, k, format!("must be {requirement}"))
        }
        CoreError::NonFinite { name } => {
            let (s, k) = key_of(name);
            l.error_at(s, k, "must be a finite number".into())
        }
        other => InputError {
            location: l.file.clone(),
            message: other.to_string(),
        },
    }
}

/// Validates a loaded case and resolves it into a [`BarSetup`].
pub fn prepare(l: &Loaded) -> Result<BarSetup, InputError> {
    let c = &l.case;
    match c.case.kind.as_str() {
        "bar1d" => {}
        other => {
            return Err(l.error_at(
                "case",
                "kind",
                format!("is `{other}`; valid kinds: `bar1d`"),
            ))
        }
    }
    match c.case.method.as_str() {
        "tsph" => {}
        "tg" | "newmark" => {
            return Err(l.error_at(
                "case",
                "method",
                format!("`{}` is not available yet; valid: `tsph`", c.case.method),
            ))
        }
        other => {
            return Err(l.error_at(
                "case",
                "method",
                format!("is `{other}`; valid methods: `tsph`"),
            ))
        }
    }
    if !matches!(c.case.precision.as_str(), "f64" | "f32") {
        return Err(l.error_at("case", "precision", "must be `f64` or `f32`".into()));
    }
    let g = &c.geometry;
    let length = g
        .length
        .ok_or_else(|| l.error_at("geometry", "length", "is required for a bar1d case".into()))?;
    if !(length.is_finite() && length > 0.0) {
        return Err(l.error_at("geometry", "length", format!("must be positive (got {length})")));
    }
    let particles = g
        .particles
        .ok_or_else(|| l.error_at("geometry", "particles", "is required for a bar1d case".into()))?;
    if particles < 2 || particles as u64 > BAR_CAPACITY as u64 {
        return Err(l.error_at(
            "geometry",
            "particles",
            format!("must be between 2 and {BAR_CAPACITY} (got {particles})"),
        ));
    }
    let m = &c.material;
    let pos = |key: &str, v: f64| -> Result<f64, InputError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(l.error_at("material", key, format!("must be positive (got {v})")))
        }
    };
    let density = pos("density", m.density)?;
    let young = pos("young", m.young)?;
    let model = match m.model.as_str() {
        "elastic" => Model::Elastic,
        "perzyna" => {
            let need = |key: &str, v: Option<f64>| {
                v.ok_or_else(|| {
                    l.error_at("material", key, "is required when model = \"perzyna\"".into())
                })
            };
            Model::Perzyna(Perzyna {
                yield_stress: need("yield_stress", m.yield_stress)?,
                hardening: need("hardening", m.hardening)?,
                fluidity: need("fluidity", m.fluidity)?,
                exponent: need("exponent", m.exponent)?,
                residual_yield: m.residual_yield.unwrap_or(0.0),
            })
        }
        other => {
            return Err(l.error_at(
                "material",
                "model",
                format!("is `{other}`; valid models: `elastic`, `perzyna`"),
            ))
        }
    };
    if m.poisson.is_some() {
        eprintln!("warning: `material.poisson` is not used by a 1D bar (uniaxial stress)");
    }
    let material = Material {
        density,
        young,
        poisson: 0.0,
        model,
    };
    material.validate().map_err(|e| core_input_error(l, e))?;
    let ld = &c.loading;
    if !ld.velocity.is_finite() {
        return Err(l.error_at("loading", "velocity", "must be a finite number".into()));
    }
    if !(ld.duration.is_finite() && ld.duration >= 0.0) {
        return Err(l.error_at("loading", "duration", format!("must be zero or positive (got {})", ld.duration)));
    }
    let t = &c.time;
    if !(t.dt.is_finite() && t.dt > 0.0) {
        return Err(l.error_at("time", "dt", format!("must be positive (got {})", t.dt)));
    }
    if !(t.end.is_finite() && t.end > 0.0) {
        return Err(l.error_at("time", "end", format!("must be positive (got {})", t.end)));
    }
    let ratio = t.end / t.dt;
    if ratio > MAX_STEPS {
        return Err(l.error_at(
            "time",
            "end",
            format!("needs {ratio:.3e} steps of dt; at most {MAX_STEPS:.0e} are allowed"),
        ));
    }
    let steps = if (ratio - ratio.round()).abs() < 1e-6 {
        ratio.round()
    } else {
        ratio.ceil()
    } as u64;
    let dx = length / (particles - 1) as f64;
    let c_wave = material.wave_speed(1);
    let limit = dx / c_wave;
    if t.dt > limit * (1.0 + 1e-12) && !t.allow_unstable {
        return Err(l.error_at(
            "time",
            "dt",
            format!(
                "= {} s is above the stability limit dx/c = {limit:.6e} s (Courant number {:.4} > 1); \
                 lower it or set time.allow_unstable = true",
                t.dt,
                t.dt / limit
            ),
        ));
    }
    let k = &c.kernel;
    let interpolation = match k.interpolation.as_str() {
        "linear" => Interpolation::Linear,
        "shepard" => Interpolation::Shepard,
        other => {
            return Err(l.error_at(
                "kernel",
                "interpolation",
                format!("is `{other}`; valid: `linear`, `shepard`"),
            ))
        }
    };
    let gradient = match k.gradient.as_str() {
        "difference" => Gradient::Difference,
        "printed" => Gradient::Printed,
        other => {
            return Err(l.error_at(
                "kernel",
                "gradient",
                format!("is `{other}`; valid: `difference`, `printed`"),
            ))
        }
    };
    if !(k.h_over_dx.is_finite() && (0.5..=4.0).contains(&k.h_over_dx)) {
        return Err(l.error_at(
            "kernel",
            "h_over_dx",
            format!("must be between 0.5 and 4 (got {})", k.h_over_dx),
        ));
    }
    let mut probes = Vec::new();
    let sections: Vec<crate::case::ProbeSection> = if c.probe.is_empty() {
        ["sigma_L", "v_mid"]
            .iter()
            .map(|n| crate::case::ProbeSection {
                name: n.to_string(),
                field: None,
                x: None,
            })
            .collect()
    } else {
        c.probe.clone()
    };
    for p in &sections {
        let (field, x) = match (p.name.as_str(), &p.field, p.x) {
            (_, Some(f), Some(x)) => {
                let field = parse_field(f, 1).ok_or_else(|| {
                    l.error_at("probe", "field", format!("`{f}` is not a 1D field; valid: sigma, v, evp"))
                })?;
                (field, x)
            }
            ("sigma_L", None, None) => (Field::Stress(0), length),
            ("v_mid", None, None) => (Field::Velocity(0), 0.5 * length),
            (n, _, _) => {
                return Err(l.error_at(
                    "probe",
                    "name",
                    format!("`{n}` needs both `field` and `x` (predefined names: sigma_L, v_mid)"),
                ))
            }
        };
        if !(x.is_finite() && (0.0..=length).contains(&x)) {
            return Err(l.error_at("probe", "x", format!("= {x} is outside the bar [0, {length}]")));
        }
        if probes.iter().any(|q: &ProbeSpec| q.name == p.name) {
            return Err(l.error_at("probe", "name", format!("`{}` is used twice", p.name)));
        }
        if p.name.is_empty() || p.name.contains([',', '"', '\n']) {
            return Err(l.error_at("probe", "name", "must be non-empty without commas or quotes".into()));
        }
        probes.push(ProbeSpec {
            name: p.name.clone(),
            field,
            x,
        });
    }
    let name = c.case.name.clone().unwrap_or_else(|| {
        Path::new(&l.file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "case".into())
    });
    Ok(BarSetup {
        name,
        precision: c.case.precision.clone(),
        length,
        particles: particles as usize,
        material,
        v0: ld.velocity,
        duration: ld.duration,
        dt: t.dt,
        steps,
        kernel: Kernel {
            h_over_dx: k.h_over_dx,
            interpolation,
            gradient,
        },
        probes,
    })
}

impl BarSetup {
    /// The analytical reference of a probe, where there is one.
    pub fn reference(&self, p: &ProbeSpec) -> Option<Reference> {
        let bar = ElasticBar {
            length: self.length,
            density: self.material.density,
            young: self.material.young,
            v0: self.v0,
            duration: self.duration,
        };
        match (&self.material.model, p.field) {
            (Model::Elastic, Field::Stress(0) | Field::Velocity(0)) => Some(Reference::Elastic(bar)),
            (Model::Perzyna(pz), Field::Stress(0))
                if pz.exponent == 0.0 && (p.x - self.length).abs() <= 1e-9 * self.length =>
            {
                PerzynaN0Wall::new(bar, pz.yield_stress, pz.hardening, pz.fluidity)
                    .map(|(w, end)| Reference::Eq38(w, end))
            }
            _ => None,
        }
    }

    /// The reference value of probe `p` at time `t` and the end of the window where it holds.
    pub fn reference_fn(&self, p: &ProbeSpec) -> Option<(RefFn, f64, &'static str)> {
        let r = self.reference(p)?;
        let x = p.x;
        Some(match r {
            Reference::Elastic(b) => {
                let f: RefFn = match p.field {
                    Field::Velocity(_) => Box::new(move |t| b.velocity(x, t)),
                    _ => Box::new(move |t| b.stress(x, t)),
                };
                (f, f64::INFINITY, r.describe())
            }
            Reference::Eq38(w, end) => (Box::new(move |t| w.stress(t)), end, r.describe()),
        })
    }

    fn problem<T: Real>(&self) -> Result<Problem<T, 1>, CoreError> {
        let lattice = Lattice::new([self.particles], [T::of(self.length)])?;
        let m = &self.material;
        let model = match m.model {
            Model::Elastic => Model::Elastic,
            Model::Perzyna(p) => Model::Perzyna(Perzyna {
                yield_stress: T::of(p.yield_stress),
                hardening: T::of(p.hardening),
                fluidity: T::of(p.fluidity),
                exponent: T::of(p.exponent),
                residual_yield: T::of(p.residual_yield),
            }),
        };
        let mut boundary = Boundary::new();
        boundary.velocity(
            Face::low(0),
            0,
            TimeFunction::Pulse {
                value: T::of(self.v0),
                duration: T::of(self.duration),
            },
        )?;
        boundary.fixed(Face::high(0), 1)?;
        Ok(Problem {
            lattice,
            material: Material {
                density: T::of(m.density),
                young: T::of(m.young),
                poisson: T::of(m.poisson),
                model,
            },
            boundary,
            dt: T::of(self.dt),
            kernel: Kernel {
                h_over_dx: T::of(self.kernel.h_over_dx),
                interpolation: self.kernel.interpolation,
                gradient: self.kernel.gradient,
            },
        })
    }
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
    /// Courant number `c dt / dx`.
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
    /// `true` if the run reached its end time.
    pub complete: bool,
    /// Why it stopped early.
    pub failure: Option<String>,
}

/// Error figures with the name of the reference.
#[derive(Debug, Clone, Serialize)]
pub struct ProbeMetrics {
    /// The analytical reference.
    pub reference: &'static str,
    /// Figures.
    #[serde(flatten)]
    pub metrics: Metrics,
}

/// Everything a run produced in memory.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Summary.
    pub summary: Summary,
    /// `(t, samples)` rows.
    pub history: Vec<(f64, Vec<f64>)>,
}

/// Runs a prepared bar case and writes its outputs into `out`.
pub fn run_bar(s: &BarSetup, out: &Path) -> Result<Outcome, RunError> {
    std::fs::create_dir_all(out).map_err(io(out))?;
    let r = if s.precision == "f32" {
        drive::<f32>(s, out)
    } else {
        drive::<f64>(s, out)
    }?;
    finish(s, out, r)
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
}

fn drive<T: Real>(s: &BarSetup, out: &Path) -> Result<Raw, RunError> {
    let problem = s.problem::<T>().map_err(|e| RunError::Input(InputError {
        location: String::new(),
        message: e.to_string(),
    }))?;
    let h0 = problem.h0();
    let lat = problem.lattice;
    let mut ws = workspace::<T, 1, BAR_CAPACITY, BAR_ENTRIES>();
    let mut solver = Solver::new(problem, &mut ws).map_err(|e| RunError::Input(InputError {
        location: String::new(),
        message: format!("setting up the particles failed: {e}"),
    }))?;
    let probes: Vec<Probe<T>> = s
        .probes
        .iter()
        .map(|p| Probe::new(&lat, p.field, &[T::of(p.x)], h0))
        .collect::<Result<_, _>>()
        .map_err(|e| RunError::Input(InputError {
            location: String::new(),
            message: format!("probe: {e}"),
        }))?;
    let names: Vec<&str> = s.probes.iter().map(|p| p.name.as_str()).collect();
    let path = out.join("history.csv");
    let mut writer = HistoryWriter::create(&path, &names).map_err(io(&path))?;
    let mut checksum = tsph::Checksum::new();
    let mut history = Vec::with_capacity(s.steps as usize + 1);
    let mut max_speed = solver
        .real()
        .iter()
        .map(|f| f.v[0].f64().abs())
        .fold(0.0, f64::max);
    let mut record = |solver: &Solver<T, 1, BAR_CAPACITY, BAR_ENTRIES>,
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
    record(&solver, &mut history, &mut writer)?;
    let start = Instant::now();
    let mut failure = None;
    for _ in 0..s.steps {
        match solver.step() {
            Ok(rep) => {
                max_speed = max_speed.max(rep.max_speed.f64());
                record(&solver, &mut history, &mut writer)?;
            }
            Err(e) => {
                failure = Some(format!("{e} (t = {:.6e} s)", solver.steps() as f64 * s.dt + s.dt));
                break;
            }
        }
    }
    let wall = start.elapsed().as_secs_f64();
    writer.finish().map_err(io(&path))?;
    Ok(Raw {
        history,
        checksum: checksum.value(),
        max_speed,
        steps: solver.steps(),
        wall,
        failure,
    })
}

fn finish(s: &BarSetup, out: &Path, r: Raw) -> Result<Outcome, RunError> {
    let mut errors = BTreeMap::new();
    let mut metrics = BTreeMap::new();
    for (k, p) in s.probes.iter().enumerate() {
        let samples: Vec<(f64, f64)> = r.history.iter().map(|(t, row)| (*t, row[k])).collect();
        let reference = s.reference_fn(p);
        if let Some((f, end, describe)) = &reference {
            if let Some(m) = compare(&samples, *end, f) {
                errors.insert(p.name.clone(), m.l1);
                metrics.insert(
                    p.name.clone(),
                    ProbeMetrics {
                        reference: describe,
                        metrics: m,
                    },
                );
            }
        }
        let plot = probe_plot(s, p, &samples, reference.as_ref().map(|r| r.0.as_ref()));
        let path = out.join(format!("{}.svg", p.name));
        write_atomic(&path, plot.to_svg().as_bytes()).map_err(io(&path))?;
    }
    let dx = s.length / (s.particles - 1) as f64;
    let summary = Summary {
        case: s.name.clone(),
        kind: "bar1d".into(),
        method: "tsph".into(),
        precision: s.precision.clone(),
        steps: r.steps,
        dt: s.dt,
        end_time: r.steps as f64 * s.dt,
        n_real: s.particles,
        n_virtual: s.particles - 1,
        h_over_dx: s.kernel.h_over_dx,
        courant: s.material.wave_speed(1) * s.dt / dx,
        wall_seconds: r.wall,
        max_speed: r.max_speed,
        checksum: format!("{:016x}", r.checksum),
        errors,
        metrics,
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
    })
}

fn probe_plot(s: &BarSetup, p: &ProbeSpec, samples: &[(f64, f64)], reference: Option<&dyn Fn(f64) -> f64>) -> Plot {
    let (scale, unit, what) = match p.field {
        Field::Stress(_) => (1e-3, "kPa", "stress σ (tension positive)"),
        Field::Velocity(_) => (1.0, "m/s", "velocity v (along +x)"),
        Field::Evp => (1.0, "-", "equivalent viscoplastic strain"),
    };
    let mut series = Vec::new();
    if let Some(f) = reference {
        // The reference on a fine grid, so its jumps are drawn sharp.
        let end = samples.last().map_or(0.0, |x| x.0);
        let n = 4000;
        let pts = (0..=n)
            .map(|k| {
                let t = end * k as f64 / n as f64;
                (t * 1e3, f(t) * scale)
            })
            .collect();
        series.push(Series {
            label: "analytical".into(),
            color: "#d62728",
            dashed: true,
            points: pts,
        });
    }
    series.push(Series {
        label: format!("TSPH, {} particles, dt = {:e} s", s.particles, s.dt),
        color: "#1f77b4",
        dashed: false,
        points: samples.iter().map(|&(t, y)| (t * 1e3, y * scale)).collect(),
    });
    Plot {
        title: format!("{}: {} at x = {} m", s.name, p.name, p.x),
        xlabel: "time t [ms]".into(),
        ylabel: format!("{what} [{unit}]"),
        series,
        ..Default::default()
    }
}

/// The output directory's standard file names.
pub fn outputs(out: &Path) -> Vec<PathBuf> {
    vec![out.join("history.csv"), out.join("summary.json")]
}
