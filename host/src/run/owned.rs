//! [`OwnedRun`]: an open run that its caller owns, for callers that cannot lend a closure (a
//! Python object, a GUI's state): the [`Run`] of [`Run::open`] lives on a thread of its own, which
//! holds the workspace for as long as the `OwnedRun` lives and does what the caller asks of the
//! run, one request at a time. It steps, samples and records exactly as [`Run::open`] does (the
//! same solver on the same workspace tier: the same bits as `tsph run`), writes nothing and prints
//! nothing.
//!
//! ```no_run
//! use tsph_host::case::{self, setup};
//! use tsph_host::run::OwnedRun;
//!
//! let loaded = case::load(std::path::Path::new("host/cases/bar_elastic.toml"), &[]).unwrap();
//! let mut run = OwnedRun::open(setup::prepare(&loaded).unwrap()).unwrap();
//! run.step(40).unwrap();
//! let sxx = run.with(|r, _| r.snapshot().map(|s| s.fields[20].s[0])).unwrap();
//! assert!(sxx.is_some());
//! ```

use crate::case::setup::Setup;
use crate::error::RunError;
use crate::run::session::Run;
use std::sync::mpsc;

/// The probe history: `(t, samples)` rows, one at `t = 0` and one per step taken, as the
/// command's `history.csv`.
pub type History = Vec<(f64, Vec<f64>)>;

type Job = Box<dyn FnOnce(&mut Run<'_>, &mut History) + Send>;

/// Stack of the run's thread: that of a main thread (the solver's step keeps its arrays in the
/// workspace, on the heap; this is headroom, not a requirement).
const STACK: usize = 8 << 20;

/// An open run owned by its caller (see the module docs).
pub struct OwnedRun {
    setup: Setup,
    jobs: Option<mpsc::Sender<Job>>,
    thread: Option<std::thread::JoinHandle<()>>,
    steps: u64,
}

fn ended() -> RunError {
    RunError::Numerical("the run's thread has ended (a panic in the solver); open the run again".into())
}

impl OwnedRun {
    /// Opens a run of a validated case: the workspace, the particles, the initial state and the
    /// probes, as [`Run::open`] (its refusals come back the same), and the first row of the
    /// history.
    pub fn open(setup: Setup) -> Result<OwnedRun, RunError> {
        let (jobs, inbox) = mpsc::channel::<Job>();
        let (ready, opened) = mpsc::sync_channel::<Result<(), RunError>>(1);
        let s = setup.clone();
        let thread = std::thread::Builder::new()
            .name("tsph-run".into())
            .stack_size(STACK)
            .spawn(move || {
                let r = Run::open(&s, |run| {
                    let mut history = vec![(run.time(), run.probes())];
                    let _ = ready.send(Ok(()));
                    for job in inbox {
                        job(run, &mut history);
                    }
                    Ok(())
                });
                if let Err(e) = r {
                    let _ = ready.send(Err(e));
                }
            })
            .map_err(|e| RunError::Io(format!("cannot start the run's thread: {e}")))?;
        match opened.recv() {
            Ok(Ok(())) => Ok(OwnedRun { setup, jobs: Some(jobs), thread: Some(thread), steps: 0 }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(e)
            }
            Err(_) => {
                let _ = thread.join();
                Err(ended())
            }
        }
    }

    /// The case.
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The time reached [s]: steps times `dt`.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.setup.dt
    }

    /// Does `f` with the open run and its history, on the run's thread, and returns what it
    /// returns.
    pub fn with<R: Send + 'static>(&mut self, f: impl FnOnce(&mut Run<'_>, &mut History) -> R + Send + 'static) -> Result<R, RunError> {
        let (tx, rx) = mpsc::sync_channel(1);
        let jobs = self.jobs.as_ref().ok_or_else(ended)?;
        jobs.send(Box::new(move |run: &mut Run<'_>, h: &mut History| {
            let _ = tx.send((f(run, h), run.steps()));
        }))
        .map_err(|_| ended())?;
        let (r, steps) = rx.recv().map_err(|_| ended())?;
        self.steps = steps;
        Ok(r)
    }

    /// Takes `n` steps (fewer if the case's end comes first) and records the probes after each,
    /// as [`Run::step`]: a failing step ends them with [`RunError::Numerical`], the run left at
    /// the last step taken (the row of a step beyond the blow-up bound is recorded, as the
    /// command does). Returns the steps taken.
    pub fn step(&mut self, n: u64) -> Result<u64, RunError> {
        let left = self.setup.steps.saturating_sub(self.steps);
        let s = self.setup.clone();
        self.with(move |run, history| {
            let first = run.steps();
            for _ in 0..n.min(left) {
                let (speed, _) = run.step_once().map_err(RunError::Numerical)?;
                let blown = crate::run::guard::check_speed(&s, speed, run.steps());
                crate::run::alloc::push_row(history, (run.time(), run.probes()))?;
                blown.map_err(RunError::Numerical)?;
            }
            Ok(run.steps() - first)
        })?
    }

    /// The steps from now to time `t` [s] (to a millionth of a step), at most to the case's end,
    /// as [`Run::run_to`] counts them.
    pub fn steps_to(&self, t: f64) -> u64 {
        let target = ((t / self.setup.dt) - 1e-6).ceil().max(0.0);
        let target = (target as u64).min(self.setup.steps);
        target.saturating_sub(self.steps)
    }
}

impl Drop for OwnedRun {
    /// Ends the run's thread and frees its workspace.
    fn drop(&mut self) {
        drop(self.jobs.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup(name: &str) -> Setup {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name);
        crate::case::setup::prepare(&crate::case::load(&path, &[]).unwrap()).unwrap()
    }

    /// The owned run's history is the one `tsph run` records (its checksum), in pieces of steps.
    #[test]
    fn owned_run_records_the_command_history() {
        let s = setup("bar_perzyna_n0.toml");
        let dir = std::env::temp_dir().join(format!("tsph-owned-{}", std::process::id()));
        let o = crate::run::run(&s, &dir).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        let mut run = OwnedRun::open(s.clone()).unwrap();
        assert_eq!(run.step(7).unwrap(), 7);
        while run.steps() < s.steps {
            run.step(50).unwrap();
        }
        assert_eq!(run.step(10).unwrap(), 0, "no step past the case's end");
        let h = run.with(|_, h| h.clone()).unwrap();
        assert_eq!(crate::run::checkpoint::rows_checksum(&h), crate::run::checkpoint::rows_checksum(&o.history));
        assert_eq!(run.steps_to(0.0), 0);
    }
}
