//! `tsph run`: drive the core over a validated [`Setup`], sample the probes, write the outputs.

use crate::outputs::bar;
use crate::run::checkpoint::Checkpoint;
use crate::outputs::write::{write_atomic, HistoryWriter};
use crate::case::limits::BAR_CAPACITY;
use crate::case::setup::{Method, Setup};
use crate::outputs::kind::OutputSet;
use crate::run::folder::{expected_outputs, run_files, vtu_name};
use std::path::Path;
use std::time::Instant;
use tsph::Real;

pub use crate::error::RunError;
pub use crate::error::io;
pub use crate::outputs::snapshot::Snapshot;
pub use crate::outputs::summary::Summary;
use crate::run::session::Run;
use crate::run::stepper::{check_problem, dispatch, newmark_bar, probes_of, set_initial, setup_error, with_solver, zeroed, Tiered};
use crate::run::watch::Watch;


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
        "failure": "the run has not finished: it is running (it holds tsph.lock), was killed, or failed without the room to say why here (its error is on its stderr); `tsph resume DIR` continues it from checkpoint.bin if there is one",
        "missing": ["summary"],
        "files": run_files(s),
    });
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(&v).map_err(|e| RunError::Io(e.to_string()))?;
    write_atomic(&path, format!("{json}\n").as_bytes()).map_err(io(&path))
}

/// After an output failed to be written: a summary with `complete: false`, the reason, and the
/// outputs missing (the folder was emptied when the run began, so what is there is this run's).
///
/// On a full disk the new summary cannot be created beside the old one: it then replaces the
/// placeholder in place (truncated first, so its blocks are free again); if even that fails, the
/// error says so on stderr (the placeholder's text allows for it).
fn write_incomplete(s: &Setup, out: &Path, hash: u64, why: &str, watch: &mut dyn Watch) {
    let mut missing: Vec<String> = expected_outputs(s).into_iter().filter(|f| !out.join(f).exists()).collect();
    missing.push("summary".into());
    let v = serde_json::json!({
        "case": s.name,
        "case_hash": format!("{hash:016x}"),
        "complete": false,
        "failure": why,
        "missing": missing,
        "files": run_files(s),
    });
    let path = out.join("summary.json");
    let Ok(json) = serde_json::to_string_pretty(&v) else { return };
    let bytes = format!("{json}\n");
    if write_atomic(&path, bytes.as_bytes()).is_ok() {
        return;
    }
    if let Err(e) = crate::outputs::write::overwrite(&path, bytes.as_bytes()) {
        watch.note(&format!(
            "error: {}: cannot record the failure there either ({e}); the folder's summary is the placeholder of a run that did not finish",
            path.display()
        ));
    }
}

/// As [`run`], with checkpoints, restart and the folder rules of [`crate::run::folder`].
pub fn run_with(s: &Setup, out: &Path, c: &Control) -> Result<Outcome, RunError> {
    run_watched(s, out, c, &mut crate::run::watch::Silent)
}

/// As [`run_with`], telling `watch` what happens and asking it whether to stop.
///
/// A resume checks everything it depends on (the checkpoint against the folder, the case and the
/// blow-up bounds; the restored state too) before it changes anything in the folder. A run that
/// fails after it began leaves a summary saying why, whatever the failure.
pub fn run_watched(s: &Setup, out: &Path, c: &Control, watch: &mut dyn Watch) -> Result<Outcome, RunError> {
    // The core's refusals of the case come before the folder is claimed.
    check_problem(s)?;
    let created = !out.exists();
    let lock = crate::run::folder::Lock::acquire(out, watch)?;
    let hash = crate::run::checkpoint::case_hash(&c.case_text, &c.overrides);
    match &c.resume {
        Some(k) => {
            crate::run::resume::check(s, out, k)?;
        }
        None => {
            crate::run::folder::claim(out, c.force)?;
            write_placeholder(s, out, hash)?;
        }
    }
    // Whether the folder has been changed (a fresh run's is, once claimed).
    let mut began = c.resume.is_none();
    let raw = Run::open(s, |run| {
        if let Some(k) = &c.resume {
            crate::run::resume::restore(s, run, k)?;
            // Only now, with the checkpoint restored, is the folder changed.
            crate::run::folder::prune(out, s, &k.vtu)?;
            began = true;
            write_placeholder(s, out, hash)?;
            watch.note(&format!("resuming {} ({}) from step {} of {}", out.display(), s.name, k.step, s.steps));
        }
        run_loop(s, out, run, c, watch)
    });
    let o = match raw {
        Err(RunError::Input(e)) if c.resume.is_none() => {
            crate::run::folder::discard(out, lock, created);
            return Err(RunError::Input(e));
        }
        Err(e) => Err(e),
        Ok(raw) => finish(s, out, raw, hash, watch),
    };
    // An output could not be written, or the memory was refused: the summary says so and names
    // what is missing. (A refused resume has changed nothing; a numerical failure or an
    // interrupt wrote its summary in `finish`.)
    if let (Err(RunError::Io(m)), true) = (&o, began) {
        write_incomplete(s, out, hash, m, watch);
    }
    drop(lock);
    o
}

struct Raw {
    history: Vec<(f64, Vec<f64>)>,
    max_speed: f64,
    steps: u64,
    wall: f64,
    failure: Option<String>,
    interrupted: Option<crate::error::Signal>,
    /// An output that could not be written, or memory refused, as the run went.
    io: Option<String>,
    last: Option<Snapshot>,
    vtu: Vec<(f64, String)>,
    first_yield: Option<f64>,
    iterations: u32,
    energy: Option<crate::run::energy::Ledger>,
    strain: Option<crate::run::stepper::StrainPeak>,
}

/// What a run records into its folder as it goes: `history.csv` (and the rows in memory), the VTU
/// snapshots, the checkpoints, the first yield and the solver iterations.
struct Recorder<'a> {
    s: &'a Setup,
    out: &'a Path,
    c: &'a Control,
    path: std::path::PathBuf,
    writer: HistoryWriter,
    history: Vec<(f64, Vec<f64>)>,
    snapshots: bool,
    vtu: Vec<(f64, String)>,
    every: Option<u64>,
    first_yield: Option<f64>,
    iterations: u32,
    wall_before: f64,
    start: Instant,
}

impl<'a> Recorder<'a> {
    /// Creates `history.csv` (and `vtu/` for snapshots); a resumed run takes its rows, snapshots
    /// and figures from the checkpoint.
    fn new(s: &'a Setup, out: &'a Path, run: &mut Run<'_>, c: &'a Control) -> Result<Recorder<'a>, RunError> {
        let names: Vec<&str> = s.probes.iter().map(|p| p.name.as_str()).collect();
        let path = out.join("history.csv");
        let writer = HistoryWriter::create(&path, &names).map_err(io(&path))?;
        let mut r = Recorder {
            s,
            out,
            c,
            history: crate::run::alloc::history(s.steps)?,
            path,
            writer,
            snapshots: s.method != Method::Newmark,
            vtu: Vec::new(),
            every: c.resume.as_ref().map(|k| k.every).or(c.checkpoint_every).filter(|&n| n > 0),
            first_yield: None,
            iterations: 0,
            wall_before: 0.0,
            start: Instant::now(),
        };
        if let Some(k) = &c.resume {
            r.resume(run, k)?;
        }
        if r.snapshots {
            std::fs::create_dir_all(out.join("vtu")).map_err(io(out))?;
        }
        Ok(r)
    }

    /// Restores the run and the records of the checkpoint `k`.
    /// (The run is restored already, and the rows checked: [`crate::run::resume`].)
    fn resume(&mut self, run: &mut Run<'_>, k: &Checkpoint) -> Result<(), RunError> {
        for (t, row) in &k.rows {
            self.writer.row(*t, row).map_err(io(&self.path))?;
        }
        self.history = k.rows.clone();
        run.set_max_speed(k.max_speed);
        self.wall_before = k.wall;
        self.first_yield = k.first_yield;
        self.iterations = k.iterations;
        self.vtu = k.vtu.clone();
        Ok(())
    }

    /// The wall-clock seconds of the run so far (with those before a resume).
    fn wall(&self) -> f64 {
        self.wall_before + self.start.elapsed().as_secs_f64()
    }

    /// The probes' row now.
    fn row(&mut self, run: &mut Run<'_>) -> Result<(), RunError> {
        let t = run.steps() as f64 * self.s.dt;
        let row = run.probes();
        self.writer.row(t, &row).map_err(io(&self.path))?;
        crate::run::alloc::push_row(&mut self.history, (t, row))
    }

    /// A VTU snapshot now, if the method has particles.
    fn snapshot(&mut self, run: &mut Run<'_>) -> Result<(), RunError> {
        if let Some(sn) = run.snapshot() {
            let name = vtu_name(self.s, run.steps());
            let p = self.out.join(&name);
            let bytes = crate::outputs::vtu::bytes(self.s, &sn);
            write_atomic(&p, &bytes).map_err(io(&p))?;
            self.vtu.push((sn.t, name));
        }
        Ok(())
    }

    /// A checkpoint now, `wall` seconds into the run.
    fn checkpoint(&self, run: &mut Run<'_>, wall: f64) -> Result<(), RunError> {
        let c = self.c;
        let k = Checkpoint {
            case_file: c.case_file.clone(),
            case_text: c.case_text.clone(),
            overrides: c.overrides.clone(),
            every: self.every.unwrap_or(0),
            step: run.steps(),
            rows: self.history.to_vec(),
            checksum: checksum_of(&self.history),
            max_speed: run.max_speed(),
            first_yield: self.first_yield,
            iterations: self.iterations,
            wall,
            vtu: self.vtu.to_vec(),
            state: run.stepper().save(),
        };
        let p = self.out.join(crate::run::checkpoint::FILE);
        write_atomic(&p, &k.encode()).map_err(io(&p))
    }

    /// The records of a fresh run at step 0: the picture of the body (2D and 3D, `body.svg`),
    /// its row, its snapshot, a first checkpoint (so that a run killed early resumes too).
    fn begin(&mut self, run: &mut Run<'_>) -> Result<(), RunError> {
        if self.c.resume.is_none() {
            // The picture of the body first, so that it is there while the run runs.
            if let Some(svg) = crate::outputs::picture::body_svg(self.s, self.s.normals) {
                let p = self.out.join(crate::outputs::picture::FILE);
                write_atomic(&p, svg.as_bytes()).map_err(io(&p))?;
            }
            self.row(run)?;
            if self.snapshots {
                self.snapshot(run)?;
            }
            if self.every.is_some() {
                self.checkpoint(run, 0.0)?;
            }
        }
        self.start = Instant::now();
        Ok(())
    }

    /// The records of every step taken, `iterations` solver iterations: its row.
    fn stepped(&mut self, run: &mut Run<'_>, iterations: u32) -> Result<(), RunError> {
        self.iterations = self.iterations.max(iterations);
        self.row(run)?;
        Ok(())
    }

    /// The records after a step within the blow-up bound: the first yield, a snapshot and a
    /// checkpoint when due.
    fn kept(&mut self, run: &mut Run<'_>) -> Result<(), RunError> {
        let s = self.s;
        if self.first_yield.is_none() && run.stepper().yielded() {
            self.first_yield = Some(run.steps() as f64 * s.dt);
        }
        let n = run.steps();
        if n.is_multiple_of(strain_every(s)) || n == s.steps {
            run.stepper().track_strain();
        }
        if self.snapshots && (n.is_multiple_of(s.vtu_every) || n == s.steps) {
            self.snapshot(run)?;
        }
        if let Some(e) = self.every {
            if n.is_multiple_of(e) && n < s.steps {
                self.checkpoint(run, self.wall())?;
            }
        }
        Ok(())
    }

    /// The records of the run as it ended.
    fn end(self, run: &mut Run<'_>, failure: Option<String>, interrupted: Option<crate::error::Signal>, io_failure: Option<String>) -> Result<Raw, RunError> {
        let wall = self.wall();
        let finished = self.writer.finish().map_err(io(&self.path));
        let io = match (io_failure, finished) {
            (Some(m), _) | (None, Err(RunError::Io(m))) => Some(m),
            (None, r) => r.err().map(|e| e.to_string()),
        };
        Ok(Raw {
            io,
            history: self.history,
            max_speed: run.max_speed(),
            steps: run.steps(),
            wall,
            failure,
            interrupted,
            last: run.snapshot(),
            vtu: self.vtu,
            first_yield: self.first_yield,
            iterations: self.iterations,
            energy: run.energy().cloned(),
            strain: run.stepper().max_strain(),
        })
    }
}

/// Steps between two looks at the largest strain of the run (the small-strain warning): every
/// step up to 200 steps, else about 100 looks spread evenly over the run, and its last step (a
/// look costs a gradient over every particle, a fraction of a step).
fn strain_every(s: &Setup) -> u64 {
    (s.steps / 100).max(1)
}

/// Steps the open run to the case's end, records each step, and stops early on a failure, a
/// blow-up or a stop request of `watch` (after a checkpoint).
fn run_loop(s: &Setup, out: &Path, run: &mut Run<'_>, c: &Control, watch: &mut dyn Watch) -> Result<Raw, RunError> {
    let mut rec = Recorder::new(s, out, run, c)?;
    rec.begin(run)?;
    let mut failure = None;
    let mut interrupted = None;
    let mut io_failure = None;
    let first = run.steps();
    watch.start(first, s.steps, s.dt);
    for _ in first..s.steps {
        let (speed, it) = match run.step_once() {
            Ok(r) => r,
            Err(why) => {
                failure = Some(why);
                break;
            }
        };
        // The step's state is finite (the core checks it); a speed beyond the loads' bound ends
        // the run after this row (crate::run::guard).
        let blown = crate::run::guard::check_speed(s, speed, run.steps());
        if let Err(e) = rec.stepped(run, it) {
            io_failure = Some(io_message(e)?);
            break;
        }
        if let Err(why) = blown {
            failure = Some(why);
            break;
        }
        if let Err(e) = rec.kept(run) {
            io_failure = Some(io_message(e)?);
            break;
        }
        let n = run.steps();
        watch.stepped(n);
        if n < s.steps {
            if let Some(sig) = watch.stop() {
                if let Err(e) = rec.checkpoint(run, rec.wall()) {
                    io_failure = Some(io_message(e)?);
                    break;
                }
                interrupted = Some(sig);
                break;
            }
        }
    }
    watch.end();
    rec.end(run, failure, interrupted, io_failure)
}

/// The message of an output that could not be written (or memory refused) as the run went: the
/// run stops there and keeps what it computed; any other error ends it at once.
fn io_message(e: RunError) -> Result<String, RunError> {
    match e {
        RunError::Io(m) => Ok(m),
        e => Err(e),
    }
}

fn checksum_of(rows: &[(f64, Vec<f64>)]) -> u64 {
    crate::run::checkpoint::rows_checksum(rows)
}

/// Writes the outputs of a run that ended (the probe plots, the kind's field outputs, the last
/// good snapshot of a failed run, `energy.csv`, `summary.json`) and turns its end into the
/// result: the outcome, or the failure or interrupt with its message.
fn finish(s: &Setup, out: &Path, r: Raw, hash: u64, watch: &mut dyn Watch) -> Result<Outcome, RunError> {
    let kind = OutputSet::of(s);
    if let Some(m) = &r.io {
        return Err(keep_what_can_be(s, out, &r, kind, m));
    }
    let (metrics, plots) = bar::analyse(s, &r.history);
    let written = || -> Result<_, RunError> {
        for (name, plot) in plots {
            let path = out.join(name);
            write_atomic(&path, plot.to_svg().as_bytes()).map_err(io(&path))?;
        }
        // After a failure the state is that of an incomplete step: field outputs are not written.
        // After an interrupt it is that of the last step taken: they are (the resumed run replaces
        // them).
        let band = match (&r.last, r.failure.is_none()) {
            (Some(last), true) => kind.finish(s, out, last, &r.vtu, r.first_yield)?,
            _ => None,
        };
        if r.failure.is_some() {
            write_last_good(s, out, &r, kind, watch)?;
        }
        if let Some(e) = &r.energy {
            let path = out.join("energy.csv");
            write_atomic(&path, e.csv().as_bytes()).map_err(io(&path))?;
        }
        Ok(band)
    };
    let band = match written() {
        Ok(band) => band,
        // The other outputs are still written, whatever the one that failed.
        Err(RunError::Io(m)) => return Err(keep_what_can_be(s, out, &r, kind, &m)),
        Err(e) => return Err(e),
    };
    let (failure, missing) = failure_of(s, out, &r, kind);
    let mut summary = summary_of(s, &r, hash, metrics, band, failure.clone(), missing);
    if summary.energy_balance_exceeded {
        watch.note(&format!(
            "warning: {}: energy balance error {:.3} exceeds {} (kinetic + elastic + dissipated differs from the work of the loads; see energy.csv)",
            summary.case,
            summary.energy_balance_error.unwrap_or(0.0),
            crate::run::energy::BALANCE_LIMIT
        ));
    }
    if summary.small_strain_exceeded {
        let at = r.strain.as_ref().map(|p| p.at.iter().map(|x| format!("{x:.4e}")).collect::<Vec<_>>().join(", ")).unwrap_or_default();
        watch.note(&format!(
            "warning: {}: strain {:.4} at ({at}) m, step {}, exceeds {}: tsph is a small-strain code (the kernel is Lagrangian on the reference configuration), results beyond are outside its model",
            summary.case,
            summary.max_strain.unwrap_or(0.0),
            r.strain.as_ref().map_or(0, |p| p.step),
            crate::outputs::strain::SMALL_STRAIN_LIMIT
        ));
    }
    let r = Raw { failure: crate::run::guard::seal(&mut summary).or(r.failure), ..r };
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

/// After an output could not be written as the run went (a full disk, say): the outputs that
/// can still be written from what was computed (the probe plots, the field outputs of the last
/// step taken, `energy.csv`), each tried whatever the others do; the error, for the summary that
/// [`write_incomplete`] writes.
fn keep_what_can_be(s: &Setup, out: &Path, r: &Raw, kind: OutputSet, m: &str) -> RunError {
    let (_, plots) = bar::analyse(s, &r.history);
    for (name, plot) in plots {
        let _ = write_atomic(&out.join(name), plot.to_svg().as_bytes());
    }
    if let (Some(last), None) = (&r.last, &r.failure) {
        let _ = kind.finish(s, out, last, &r.vtu, r.first_yield);
    }
    if let Some(e) = &r.energy {
        let _ = write_atomic(&out.join("energy.csv"), e.csv().as_bytes());
    }
    let when = if r.steps < s.steps { format!("the run stopped at step {} of {}", r.steps, s.steps) } else { format!("the run reached its end (step {})", r.steps) };
    RunError::Io(format!("{m}; {when}, the outputs that could be written are in {}", out.display()))
}

/// After a failure: the last good state as a VTU snapshot if the kind keeps one and it is not
/// written yet (the solver's state is that of the failed step, so the last good one is computed
/// again: runs are deterministic, the same steps give the same bits), and the `.pvd` series.
fn write_last_good(s: &Setup, out: &Path, r: &Raw, kind: OutputSet, watch: &mut dyn Watch) -> Result<(), RunError> {
    let mut vtu = r.vtu.clone();
    if kind.keeps_last_good() && !vtu.iter().any(|(_, n)| *n == vtu_name(s, r.steps)) {
        watch.note(&format!("writing the last good state (step {}): replaying the run up to it", r.steps));
        if let Some(sn) = replay(s, r.steps)? {
            let name = vtu_name(s, r.steps);
            let p = out.join(&name);
            let bytes = crate::outputs::vtu::bytes(s, &sn);
            write_atomic(&p, &bytes).map_err(io(&p))?;
            vtu.push((sn.t, name));
        }
    }
    if !vtu.is_empty() {
        crate::outputs::vtu::write_pvd(s, out, &vtu)?;
    }
    Ok(())
}

/// The summary's `failure` and `missing` of a run that ended as `r` did.
fn failure_of(s: &Setup, out: &Path, r: &Raw, kind: OutputSet) -> (Option<String>, Vec<String>) {
    let mut missing = Vec::new();
    let mut failure = r.failure.clone();
    if r.failure.is_some() {
        missing.extend(kind.field_files().iter().map(|f| f.to_string()));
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
    (failure, missing)
}

/// The figures of a run that ended as `r` did, for `summary.json`.
fn summary_of(
    s: &Setup,
    r: &Raw,
    hash: u64,
    metrics: std::collections::BTreeMap<String, bar::ProbeMetrics>,
    band: Option<crate::outputs::specimen::BandReport>,
    failure: Option<String>,
    missing: Vec<String>,
) -> Summary {
    let (n_real, n_virtual) = s.geometry.counts_for(&s.method);
    let errors = metrics.iter().map(|(k, m)| (k.clone(), m.metrics.l1)).collect();
    Summary {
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
        courant: s.materials.iter().map(|m| m.material.wave_speed(s.geometry.dim())).fold(s.material.wave_speed(s.geometry.dim()), f64::max) * s.dt / s.geometry.min_spacing(),
        wall_seconds: r.wall,
        max_speed: r.max_speed,
        checksum: format!("{:016x}", checksum_of(&r.history)),
        errors,
        metrics,
        first_yield_time: r.first_yield,
        energy_balance_error: r.energy.as_ref().and_then(|e| e.balance_error()),
        energy_balance_exceeded: r.energy.as_ref().and_then(|e| e.balance_error()).is_some_and(|e| e > crate::run::energy::BALANCE_LIMIT),
        max_strain: r.strain.as_ref().map(|p| p.value),
        small_strain_exceeded: r.strain.as_ref().is_some_and(|p| p.value > crate::outputs::strain::SMALL_STRAIN_LIMIT),
        band,
        complete: failure.is_none(),
        failure,
        missing,
        files: run_files(s),
    }
}

/// The real particles after `steps` steps of a validated SPH case, computed again from the
/// start (for the last good state of a failed run); `None` for Newmark.
fn replay(s: &Setup, steps: u64) -> Result<Option<Snapshot>, RunError> {
    struct Replay(u64);
    impl Tiered for Replay {
        type Out = Option<Snapshot>;
        fn go<T: Real, const D: usize, const N: usize, const E: usize>(self, s: &Setup) -> Result<Self::Out, RunError> {
            with_solver::<T, D, N, E, _>(s, |mut solver, h0, lat| {
                // From the same start as the run: its `[initial]` state, if any.
                set_initial(s, &mut solver)?;
                for _ in 0..self.0 {
                    solver
                        .step_with(&crate::run::par::host_exec())
                        .map_err(|e| RunError::Numerical(format!("replaying the run: {e}")))?;
                }
                let strain = crate::outputs::strain::StrainOp::build(&lat, h0, solver.problem().kernel.shape);
                Ok(Some(crate::outputs::strain::with_strain(Snapshot::of(&solver), &strain)))
            })
        }
    }
    if s.method == Method::Newmark {
        return Ok(None);
    }
    dispatch(s, crate::run::alloc::fits_small(s), Replay(steps))
}

/// What `tsph check` measures of a case on this machine, to estimate the run's wall time
/// ([`Timing::total`]): the run is opened as `tsph run` opens it and its first steps are taken
/// with what the run does at every step (the step with its energy ledger, the probes' row
/// formatted as `history.csv` writes it, the strain look at its cadence), then its outputs are
/// written once into a temporary folder (a VTU snapshot, the field outputs of the kind), so that
/// each cost is one of this machine, method, limiter, material and lattice.
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    /// The solver's memory in bytes (0 for Newmark).
    pub used_bytes: usize,
    /// Seconds to open the run (workspace, particles, neighbours, corrected kernels, probes).
    pub setup: f64,
    /// Seconds per step, with its records.
    pub per_step: f64,
    /// Steps timed.
    pub steps_timed: u64,
    /// Particles stepped (real and virtual; Newmark: nodes and elements).
    pub particles: usize,
    /// Seconds per VTU snapshot (built, encoded, written and synced to disk).
    pub per_snapshot: f64,
    /// VTU snapshots the run writes.
    pub snapshots: u64,
    /// Seconds of the end outputs (the kind's field outputs, `energy.csv` scaled to the run's
    /// steps).
    pub end: f64,
    /// Seconds to write a small file and sync it to disk (as every output is written,
    /// [`write_atomic`]).
    pub per_file: f64,
    /// The small files the run writes besides the VTU snapshots and the field outputs: the
    /// probe plots, `summary.json` (twice: a placeholder first), `history.csv`, `energy.csv`, the
    /// `.pvd` series, `body.svg`.
    pub small_files: u64,
    /// Bytes of one VTU snapshot as written from the last state timed.
    pub snapshot_bytes: u64,
    /// The kind's field outputs as written from the last state timed, with their bytes (by
    /// name, sorted), and `energy.csv` with its bytes scaled to the run's steps.
    pub files: Vec<(String, u64)>,
}

impl Timing {
    /// The run's estimated wall time [s]: setup, steps, snapshots, end outputs and the small
    /// files.
    pub fn total(&self, steps: u64) -> f64 {
        self.setup + self.per_step * steps as f64 + self.per_snapshot * self.snapshots as f64 + self.end + self.per_file * self.small_files as f64
    }

    /// The measured cost of one particle and step [s].
    pub fn per_particle_step(&self) -> f64 {
        self.per_step / self.particles.max(1) as f64
    }
}

/// VTU snapshots a run of `s` writes: one at step 0, one every `output.interval`, one at the end
/// (none for Newmark).
pub fn snapshot_count(s: &Setup) -> u64 {
    if s.method == Method::Newmark {
        return 0;
    }
    s.steps / s.vtu_every + 1 + u64::from(!s.steps.is_multiple_of(s.vtu_every))
}

/// For `tsph check`: sets a validated case up as a run does (so the core's own refusals show)
/// and measures it ([`Timing`]): at most 200 steps, or about half a second of them; three VTU
/// snapshots and the end outputs written into a temporary folder, removed afterwards.
pub fn estimate(s: &Setup) -> Result<Timing, RunError> {
    const BUDGET: f64 = 0.5;
    const MAX: u64 = 200;
    struct Memory;
    impl Tiered for Memory {
        type Out = usize;
        fn go<T: Real, const D: usize, const N: usize, const E: usize>(self, s: &Setup) -> Result<Self::Out, RunError> {
            with_solver::<T, D, N, E, _>(s, |solver, h0, lat| {
                probes_of(s, &lat, h0)?;
                Ok(solver.used_bytes())
            })
        }
    }
    let first = Instant::now();
    let used_bytes = if s.method == Method::Newmark {
        let bar = newmark_bar::<f64>(s, "Newmark runs the bar only")?;
        let mut ws = zeroed::<tsph::NewmarkWorkspace<f64, BAR_CAPACITY>>()?;
        tsph::Newmark::new(bar, &mut ws).map_err(|e| setup_error("setting up Newmark failed", e))?;
        0
    } else {
        // The bar and the specimen at the capacities of their kind; the 3D runs at their own
        // tiers (no further instances of the solver).
        dispatch(s, s.geometry.dim() == 3 && crate::run::alloc::fits_small(s), Memory)?
    };
    let first_setup = first.elapsed().as_secs_f64();
    let tmp = std::env::temp_dir().join(format!("tsph-check-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
    let t0 = Instant::now();
    let timing = Run::open(s, |run| {
        // The first opening's (the memory measured above): a run opens the case once, into
        // memory not touched before; this second opening reuses that memory.
        let setup = first_setup.max(t0.elapsed().as_secs_f64());
        let t1 = Instant::now();
        let mut n = 0;
        let mut line = String::new();
        while n < s.steps.min(MAX) && t1.elapsed().as_secs_f64() < BUDGET {
            if run.step_once().is_err() {
                break;
            }
            n += 1;
            line.clear();
            use std::fmt::Write as _;
            let _ = write!(line, "{:e}", run.time());
            for v in run.probes() {
                let _ = write!(line, ",{v:e}");
            }
            if n.is_multiple_of(strain_every(s)) {
                run.stepper().track_strain();
            }
        }
        let per_step = t1.elapsed().as_secs_f64() / n.max(1) as f64;
        let mut per_snapshot = 0.0;
        let mut snapshot_bytes = 0;
        let last = run.snapshot();
        if let Some(sn) = &last {
            let t2 = Instant::now();
            for k in 0..3 {
                let sn = run.snapshot().unwrap_or_else(|| sn.clone());
                let p = tmp.join(format!("snapshot_{k}.vtu"));
                let bytes = crate::outputs::vtu::bytes(s, &sn);
                snapshot_bytes = bytes.len() as u64;
                write_atomic(&p, &bytes).map_err(io(&p))?;
            }
            per_snapshot = t2.elapsed().as_secs_f64() / 3.0;
        }
        let t3 = Instant::now();
        if let Some(sn) = &last {
            OutputSet::of(s).finish(s, &tmp, sn, &[], None)?;
        }
        let mut end = t3.elapsed().as_secs_f64();
        let mut files: Vec<(String, u64)> = std::fs::read_dir(&tmp)
            .map_err(io(&tmp))?
            .flatten()
            .filter_map(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                let keep = !(name.starts_with("snapshot_") || name.ends_with(".pvd") || name.ends_with(".part"));
                Some((name, e.metadata().ok()?.len())).filter(|_| keep)
            })
            .collect();
        if let Some(e) = run.energy() {
            let t4 = Instant::now();
            // Its rows so far, formatted as at the end: scaled to the run's steps.
            let csv = std::hint::black_box(e.csv());
            let scale = (s.steps + 1) as f64 / (n + 1) as f64;
            end += t4.elapsed().as_secs_f64() * scale;
            files.push(("energy.csv".into(), (csv.len() as f64 * scale) as u64));
        }
        files.sort();
        let t5 = Instant::now();
        for k in 0..3 {
            let p = tmp.join(format!("small_{k}.txt"));
            write_atomic(&p, &[b'x'; 1000]).map_err(io(&p))?;
        }
        let per_file = t5.elapsed().as_secs_f64() / 3.0;
        let small_files = s.probes.len() as u64 + 3 + u64::from(run.energy().is_some()) + u64::from(last.is_some()) + u64::from(s.geometry.dim() > 1);
        let (r, v) = s.geometry.counts_for(&s.method);
        Ok(Timing { used_bytes, setup, per_step, steps_timed: n, particles: r + v, per_snapshot, snapshots: snapshot_count(s), end, per_file, small_files, snapshot_bytes, files })
    });
    let _ = std::fs::remove_dir_all(&tmp);
    timing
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
                    crate::run::guard::check_speed(s, r.max_speed.f64(), solver.steps()).map_err(RunError::Numerical)?;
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
            crate::run::guard::check_speed(s, v, nm.steps()).map_err(RunError::Numerical)?;
            vmax = vmax.max(v);
        }
        return Ok(vmax);
    }
    dispatch(s, crate::run::alloc::fits_small(s), Smoke(max_steps))
}
