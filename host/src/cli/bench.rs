//! `tsph bench`: fixed, deterministic workloads timed per particle-step, with a checksum of the
//! result so that a benchmark computing the wrong thing is caught.

use tsph_host::note;
use tsph_host::run::stepper::zeroed;
use tsph_host::run::RunError;
use tsph_host::case::limits::{BAR_CAPACITY, SPECIMEN_CAPACITY};
use tsph_host::case::setup::{self, Method, Setup};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;
use tsph::{Real, Solver, Workspace};

/// One workload's figures.
#[derive(Debug, Clone, Serialize)]
pub struct Figures {
    /// Workload name.
    pub name: String,
    /// `tsph` or `tg`.
    pub method: String,
    /// Real particles.
    pub particles: usize,
    /// Steps timed (after two untimed warm-up steps), in five equal batches.
    pub steps: u64,
    /// Nanoseconds per real particle and full step (both Taylor steps, virtual work included),
    /// in the fastest batch (the one least disturbed by the rest of the machine).
    pub ns_per_particle_step: f64,
    /// The same over all the timed steps.
    pub ns_per_particle_step_mean: f64,
    /// Particle-steps per second of the fastest batch.
    pub particle_steps_per_second: f64,
    /// Bytes of workspace per real particle.
    pub bytes_per_particle: f64,
    /// Setup (neighbour search and corrected weights) [s].
    pub setup_seconds: f64,
    /// FNV-1a 64 over the final real-particle unknowns (as f64), 16 hex digits.
    pub checksum: String,
    /// Threads of the executor (1: serial).
    pub threads: usize,
}

/// All workloads.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Machine and build.
    pub machine: String,
    /// Figures per workload.
    pub workloads: Vec<Figures>,
}

/// The methods of the workloads (`--method`).
pub const METHODS: [&str; 4] = ["tsph", "tsph-monotone", "tsph-f32", "tg"];

/// Batches of timed steps per workload.
pub const BATCHES: u64 = 5;

/// The human table of `r` (`tsph bench` without `--json`): a header and one row per workload,
/// every column as wide as its widest cell (workload names and methods of any length) and two
/// spaces between columns; the workload, the method and the checksum left-aligned, the numbers
/// right-aligned. No trailing spaces.
pub fn table(r: &Report) -> String {
    const HEAD: [&str; 11] = ["workload", "method", "particles", "steps", "ns/p-step", "mean", "p-steps/s", "B/particle", "setup s", "threads", "checksum"];
    const LEFT: [bool; 11] = [true, true, false, false, false, false, false, false, false, false, true];
    let mut rows: Vec<Vec<String>> = vec![HEAD.iter().map(|h| h.to_string()).collect()];
    for w in &r.workloads {
        rows.push(vec![
            w.name.clone(),
            w.method.clone(),
            w.particles.to_string(),
            w.steps.to_string(),
            format!("{:.1}", w.ns_per_particle_step),
            format!("{:.1}", w.ns_per_particle_step_mean),
            format!("{:.3e}", w.particle_steps_per_second),
            format!("{:.0}", w.bytes_per_particle),
            format!("{:.4}", w.setup_seconds),
            w.threads.to_string(),
            w.checksum.clone(),
        ]);
    }
    let widths: Vec<usize> = (0..HEAD.len()).map(|k| rows.iter().map(|r| r[k].chars().count()).max().unwrap_or(0)).collect();
    let mut o = String::new();
    for row in &rows {
        let cells: Vec<String> = row
            .iter()
            .zip(&widths)
            .zip(LEFT)
            .map(|((c, &w), left)| if left { format!("{c:<w$}") } else { format!("{c:>w$}") })
            .collect();
        o.push_str(cells.join("  ").trim_end());
        o.push('\n');
    }
    o
}

fn time<T: Real, const D: usize, const N: usize, const E: usize>(s: &Setup, name: &str, steps: u64) -> Result<Figures, RunError> {
    time_with::<T, D, N, E, tsph::Serial>(s, name, steps, &tsph::Serial, 1)
}

fn time_with<T: Real, const D: usize, const N: usize, const E: usize, X: tsph::Exec>(
    s: &Setup,
    name: &str,
    steps: u64,
    exec: &X,
    threads: usize,
) -> Result<Figures, RunError> {
    let problem = s.problem::<T, D>().map_err(|e| RunError::Numerical(e.to_string()))?;
    let mut ws = zeroed::<Workspace<T, D, N, E>>()?;
    let mut fem = zeroed::<tsph::FemWorkspace<T, N, E>>()?;
    let t0 = Instant::now();
    let mut solver = if matches!(problem.method, tsph::Method::TaylorGalerkin { mass: tsph::Mass::Consistent { .. }, .. }) {
        Solver::with_fem(problem, &mut ws, &mut fem)
    } else {
        Solver::new(problem, &mut ws)
    }
    .map_err(|e| RunError::Numerical(e.to_string()))?;
    let setup_seconds = t0.elapsed().as_secs_f64();
    // Two untimed steps first: they touch every page of the workspace (allocated zeroed and
    // lazily), so the timed steps measure the step, not page faults.
    for _ in 0..2 {
        solver.step_with(exec).map_err(|e| RunError::Numerical(e.to_string()))?;
    }
    // Five batches: the fastest says what the code does, the mean what this run got.
    let batches = BATCHES.min(steps.max(1));
    let mut done = 0;
    let (mut best, mut total) = (f64::INFINITY, 0.0);
    for b in 0..batches {
        let k = (steps * (b + 1)) / batches - done;
        let t1 = Instant::now();
        for _ in 0..k {
            solver.step_with(exec).map_err(|e| RunError::Numerical(e.to_string()))?;
        }
        let dt = t1.elapsed().as_secs_f64();
        total += dt;
        if k > 0 {
            best = best.min(dt / k as f64);
        }
        done += k;
    }
    // Per particle of the body (every lattice slot of a box; a holed plate's slots in the hole
    // hold no particle).
    let lat = solver.problem().lattice;
    let n = (0..solver.real().len()).filter(|&i| lat.present(tsph::Set::Real, i)).count().max(1);
    let mut h = tsph::Checksum::new();
    for f in solver.real() {
        for x in f.s.iter().chain(f.v.iter()) {
            h.push(x.f64());
        }
        h.push(f.evp.f64());
    }
    let ps = (n as f64) * steps as f64;
    Ok(Figures {
        name: name.into(),
        method: s.method.name().into(),
        particles: n,
        steps,
        ns_per_particle_step: best * 1e9 / n as f64,
        ns_per_particle_step_mean: total * 1e9 / ps,
        particle_steps_per_second: n as f64 / best,
        bytes_per_particle: solver.used_bytes() as f64 / n as f64,
        setup_seconds,
        checksum: format!("{:016x}", h.value()),
        threads,
    })
}

/// The build's description: target, CPU features that change code generation, and the CPU.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| c.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string()))
        .unwrap_or_else(|| "unknown CPU".into());
    let mut feats = Vec::new();
    if cfg!(target_feature = "avx512f") {
        feats.push("avx512f");
    }
    if cfg!(target_feature = "avx2") {
        feats.push("avx2");
    }
    if cfg!(target_feature = "fma") {
        feats.push("fma");
    }
    let build = if feats.is_empty() {
        format!("portable {} build", std::env::consts::ARCH)
    } else {
        format!("{} build with target features {}", std::env::consts::ARCH, feats.join("+"))
    };
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    format!("{cpu}, {cores} cores; {build}; executor threads per workload in `threads`")
}

/// Runs the fixed workloads. `quick` shortens them (for tests); `only` and `method` select the
/// workloads of one name and of one method (`tsph`, `tg`).
pub fn bench(cases: Option<&Path>, quick: bool, progress: bool, only: Option<&str>, method: Option<&str>) -> Result<Report, RunError> {
    let spec = |nx: usize, ny: usize, method: &str| -> Result<Setup, RunError> {
        let dt = 4e-5 * 20.0 / (nx - 1) as f64;
        let mut set = vec![
            format!("geometry.nx={nx}"),
            format!("geometry.ny={ny}"),
            format!("time.dt={dt:e}"),
            "time.end=1.0".into(),
        ];
        if method == "tg" {
            set.push("case.method=tg".into());
            set.push(format!("time.dt={:e}", dt / 2.0));
        }
        let l = tsph_host::case::shipped::load(cases, "specimen_2d.toml", &set)?;
        Ok(setup::prepare(&l)?)
    };
    // The 3D block: block3d_pulse.toml (elastic, a velocity pulse on the top, symmetric sides) on
    // 0.5 x 1 x 0.5 m with equal spacings and the case's Courant number 0.37.
    let block = |nx: usize, ny: usize, nz: usize| -> Result<Setup, RunError> {
        let set = vec![
            "geometry.width=0.5".into(),
            "geometry.depth=0.5".into(),
            format!("geometry.nx={nx}"),
            format!("geometry.ny={ny}"),
            format!("geometry.nz={nz}"),
            format!("time.dt={:e}", 4e-5 * 40.0 / (ny - 1) as f64),
            "time.end=1.0".into(),
            "output.plane_z=0.25".into(),
        ];
        let l = tsph_host::case::shipped::load(cases, "block3d_pulse.toml", &set)?;
        Ok(setup::prepare(&l)?)
    };
    // The holed plate: plate_hole.toml (the paper's specimen, material and load, with a central
    // hole of radius 0.1 m: 16 spacings) on the lattice of `specimen_81x161`, at its time step
    // (the same Courant number), with the specimen's scheme (`none`) for `tsph`.
    let holed = |limiter: &str| -> Result<Setup, RunError> {
        let set = vec!["geometry.nx=81".into(), "geometry.ny=161".into(), "time.dt=1e-5".into(), "time.end=1.0".into(), format!("scheme.limiter={limiter}")];
        let l = tsph_host::case::shipped::load(cases, "plate_hole.toml", &set)?;
        Ok(setup::prepare(&l)?)
    };
    const NAMES: [&str; 8] = ["bar_1d", "specimen_2d", "specimen_81x161", "plate_hole_81x161", "specimen_201x401", "specimen_401x801", "block_41x81x41", "block_61x121x61"];
    if let Some(o) = only.filter(|o| !NAMES.contains(o)) {
        return Err(RunError::Input(tsph_host::case::file::InputError {
            location: "--only".into(),
            message: format!("no workload `{}`; workloads: {}", tsph_host::case::file::clip(o), NAMES.join(", ")),
        }));
    }
    let q = |n: u64| if quick { (n / 20).max(2) } else { n };
    let mut out = Vec::new();
    let want = |name: &str| only.is_none_or(|o| o == name);
    let (tsph_on, tg_on) = (method.is_none_or(|m| m == "tsph"), method.is_none_or(|m| m == "tg"));
    let mono_on = method.is_none_or(|m| m == "tsph-monotone");
    let f32_on = method.is_none_or(|m| m == "tsph-f32");
    // The default limited scheme (`tsph::Limiter::DEFAULT`, `limiter = "smooth"`) on the same
    // workload; named `tsph-monotone` as before issue 25, when the default was `monotone`.
    let monotone = |s: &Setup| {
        let mut s = s.clone();
        s.limiter = tsph::Limiter::DEFAULT;
        s
    };
    let relabel = |mut f: Figures| {
        f.method = "tsph-monotone".into();
        f
    };
    // The progress lines come as the workloads end: aligned on the longest name and method of
    // any workload (the table at the end is aligned on those it has).
    let name_w = NAMES.iter().map(|n| n.len()).max().unwrap_or(0);
    let method_w = METHODS.iter().map(|m| m.len()).max().unwrap_or(0);
    let mut push = |f: Figures| {
        if progress {
            note!(
                "{:<name_w$}  {:<method_w$}  {:>7} particles {:>6} steps {:>8.1} ns/particle-step ({} thread{})",
                f.name, f.method, f.particles, f.steps, f.ns_per_particle_step, f.threads, if f.threads == 1 { "" } else { "s" }
            );
        }
        out.push(f);
    };
    if want("bar_1d") {
        let l = tsph_host::case::shipped::load(cases, "bar_elastic.toml", &["time.end=1.0".into()])?;
        let bar = setup::prepare(&l)?;
        if tsph_on {
            push(time::<f64, 1, BAR_CAPACITY, { 4 * BAR_CAPACITY }>(&bar, "bar_1d", q(20_000))?);
        }
        if mono_on {
            push(relabel(time::<f64, 1, BAR_CAPACITY, { 4 * BAR_CAPACITY }>(&monotone(&bar), "bar_1d", q(20_000))?));
        }
        if tg_on {
            let mut bar_tg = bar.clone();
            bar_tg.method = Method::Tg { mass: tsph::Mass::Consistent { tolerance: 1e-10, max_iterations: 200 }, diagonal: tsph::Diagonal::Up };
            bar_tg.dt = 1e-5;
            push(time::<f64, 1, BAR_CAPACITY, { 4 * BAR_CAPACITY }>(&bar_tg, "bar_1d", q(5_000))?);
        }
    }
    const NS: usize = SPECIMEN_CAPACITY;
    const ES: usize = tsph_host::case::limits::SPECIMEN_ENTRIES;
    for (name, nx, ny, steps) in [
        ("specimen_2d", 21, 41, 2_000u64),
        ("specimen_81x161", 81, 161, 200),
        ("specimen_201x401", 201, 401, 30),
        ("specimen_401x801", 401, 801, 16),
    ] {
        if !want(name) {
            continue;
        }
        if tsph_on {
            push(time::<f64, 2, NS, ES>(&spec(nx, ny, "tsph")?, name, q(steps))?);
            if tsph_host::run::par::threads() > 1 {
                let e = tsph_host::run::par::host_exec();
                push(time_with::<f64, 2, NS, ES, _>(&spec(nx, ny, "tsph")?, name, q(steps), &e, tsph_host::run::par::threads())?);
            }
        }
        if mono_on {
            push(relabel(time::<f64, 2, NS, ES>(&monotone(&spec(nx, ny, "tsph")?), name, q(steps))?));
            if tsph_host::run::par::threads() > 1 {
                let e = tsph_host::run::par::host_exec();
                push(relabel(time_with::<f64, 2, NS, ES, _>(&monotone(&spec(nx, ny, "tsph")?), name, q(steps), &e, tsph_host::run::par::threads())?));
            }
        }
        if f32_on {
            // The paper's scheme in f32 (single precision, the lane groups as in f64).
            let mut f = time::<f32, 2, NS, ES>(&spec(nx, ny, "tsph")?, name, q(steps))?;
            f.method = "tsph-f32".into();
            push(f);
        }
        if tg_on {
            push(time::<f64, 2, NS, ES>(&spec(nx, ny, "tg")?, name, q((steps / 4).max(2)))?);
        }
    }
    if want("plate_hole_81x161") {
        let name = "plate_hole_81x161";
        if tsph_on {
            push(time::<f64, 2, NS, ES>(&holed("none")?, name, q(200))?);
        }
        if mono_on {
            push(relabel(time::<f64, 2, NS, ES>(&holed("smooth")?, name, q(200))?));
        }
    }
    const NB: usize = tsph_host::case::limits::BLOCK_CAPACITY;
    const EB: usize = tsph_host::case::limits::BLOCK_ENTRIES;
    for (name, nx, ny, nz, steps) in [("block_41x81x41", 41, 81, 41, 20u64), ("block_61x121x61", 61, 121, 61, 6)] {
        if !want(name) {
            continue;
        }
        let b = block(nx, ny, nz)?;
        if tsph_on {
            push(time::<f64, 3, NB, EB>(&{ let mut b = b.clone(); b.limiter = tsph::Limiter::None; b }, name, q(steps))?);
            if tsph_host::run::par::threads() > 1 {
                let e = tsph_host::run::par::host_exec();
                push(time_with::<f64, 3, NB, EB, _>(&{ let mut b = b.clone(); b.limiter = tsph::Limiter::None; b }, name, q(steps), &e, tsph_host::run::par::threads())?);
            }
        }
        if mono_on {
            push(relabel(time::<f64, 3, NB, EB>(&monotone(&b), name, q(steps))?));
            if tsph_host::run::par::threads() > 1 {
                let e = tsph_host::run::par::host_exec();
                push(relabel(time_with::<f64, 3, NB, EB, _>(&monotone(&b), name, q(steps), &e, tsph_host::run::par::threads())?));
            }
        }
    }
    Ok(Report {
        machine: machine(),
        workloads: out,
    })
}
