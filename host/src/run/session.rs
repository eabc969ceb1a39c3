//! [`Run`]: an open run of a validated case, stepped by its caller. It writes nothing, prints
//! nothing and never ends the process; [`crate::run::drive`] records a run into an output folder
//! on top of it, a library user steps it and reads its fields, probes and energy.
//!
//! ```no_run
//! use tsph_host::case::{self, setup};
//! use tsph_host::run::Run;
//!
//! let loaded = case::load(std::path::Path::new("host/cases/bar_elastic.toml"), &[]).unwrap();
//! let s = setup::prepare(&loaded).unwrap();
//! let sigma = Run::open(&s, |run| {
//!     run.run_to(2.0e-3)?;
//!     let snap = run.snapshot().expect("TSPH keeps its particles");
//!     Ok(snap.fields[20].s[0]) // sxx [Pa], tension positive, at x = 0.2 m
//! })
//! .unwrap();
//! assert!((sigma + 4.0e5).abs() < 4.0e4);
//! ```

use crate::case::limits::{BAR_CAPACITY, SMALL};
use crate::case::setup::{Method, Setup};
use crate::error::RunError;
use crate::outputs::snapshot::Snapshot;
use crate::run::energy::Ledger;
use crate::run::stepper::{dispatch, newmark_bar, set_initial, setup_error, with_solver, zeroed, NewmarkRun, SphRun, Stepper, Tiered};
use tsph::Real;

/// An open run of a validated case: the solver of its method on a workspace of its tier.
pub struct Run<'a> {
    setup: &'a Setup,
    stepper: &'a mut dyn Stepper,
    max_speed: f64,
}

impl<'a> Run<'a> {
    /// Sets the case up (workspace, particles, initial state, probes) and hands the open run to
    /// `body`; the workspace is released when `body` returns. A refusal of the core comes back as
    /// [`RunError::Input`], as from `tsph run`.
    pub fn open<R>(s: &Setup, body: impl FnOnce(&mut Run<'_>) -> Result<R, RunError>) -> Result<R, RunError> {
        // A thin generic shell over one non-generic opening: the solver's instantiations (every
        // dimension, precision, tier and material path) are compiled once, in this crate, not
        // again for each caller's closure (a test binary that opened a run took minutes to build).
        let mut body = Some(body);
        let mut out = None;
        Run::open_dyn(s, &mut |run: &mut Run<'_>| {
            let body = body.take().ok_or_else(called_twice)?;
            out = Some(body(run)?);
            Ok(())
        })?;
        out.ok_or_else(called_twice)
    }

    fn open_dyn(s: &Setup, body: &mut dyn FnMut(&mut Run<'_>) -> Result<(), RunError>) -> Result<(), RunError> {
        let small = crate::run::alloc::fits_small(s);
        match (s.method == Method::Newmark, s.precision == "f32", small) {
            (true, true, true) => open_newmark::<f32, SMALL, ()>(s, body),
            (true, false, true) => open_newmark::<f64, SMALL, ()>(s, body),
            (true, true, false) => open_newmark::<f32, BAR_CAPACITY, ()>(s, body),
            (true, false, false) => open_newmark::<f64, BAR_CAPACITY, ()>(s, body),
            (false, ..) => dispatch(s, small, Open(body)),
        }
    }

    fn new(setup: &'a Setup, stepper: &'a mut dyn Stepper) -> Run<'a> {
        let max_speed = stepper.speed_now();
        Run { setup, stepper, max_speed }
    }

    /// The case.
    pub fn setup(&self) -> &Setup {
        self.setup
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.stepper.steps()
    }

    /// The time reached [s]: steps times `dt`.
    pub fn time(&self) -> f64 {
        self.steps() as f64 * self.setup.dt
    }

    /// Takes `n` steps. A step that fails (a non-finite state, a speed beyond the blow-up bound
    /// of [`crate::run::guard`]) ends them with [`RunError::Numerical`]; the run stays at the
    /// last step taken.
    pub fn step(&mut self, n: u64) -> Result<(), RunError> {
        for _ in 0..n {
            let (speed, _) = self.step_once().map_err(RunError::Numerical)?;
            crate::run::guard::check_speed(self.setup, speed, self.steps()).map_err(RunError::Numerical)?;
        }
        Ok(())
    }

    /// Steps until the time reached is `t` [s] (to a millionth of a step), at most to the case's
    /// end.
    pub fn run_to(&mut self, t: f64) -> Result<(), RunError> {
        let target = ((t / self.setup.dt) - 1e-6).ceil().max(0.0);
        let target = (target as u64).min(self.setup.steps);
        self.step(target.saturating_sub(self.steps()))
    }

    /// The probe values now, in the case's probe order (units of each probe's field).
    pub fn probes(&self) -> Vec<f64> {
        self.stepper.sample()
    }

    /// The real particles now (positions, displacements, stress, velocity, plastic strain), in
    /// f64; `None` for Newmark, which has nodes and elements instead.
    pub fn snapshot(&self) -> Option<Snapshot> {
        self.stepper.snapshot()
    }

    /// The energy ledger so far (TSPH and Taylor-Galerkin).
    pub fn energy(&self) -> Option<&Ledger> {
        self.stepper.ledger()
    }

    /// The largest speed reached so far [m/s].
    pub fn max_speed(&self) -> f64 {
        self.max_speed
    }

    /// One step: its largest speed and solver iterations, or the failure in words (with the
    /// position of the particle it names, the time and the last good step).
    pub(crate) fn step_once(&mut self) -> Result<(f64, u32), String> {
        match self.stepper.step() {
            Ok((speed, it)) => {
                if speed.is_finite() {
                    self.max_speed = self.max_speed.max(speed);
                }
                Ok((speed, it))
            }
            Err(e) => {
                let at = match self.stepper.locate(&e).as_deref() {
                    Some([x]) => format!(", at x = {x:.6e} m"),
                    Some([x, y]) => format!(", at (x, y) = ({x:.6e}, {y:.6e}) m"),
                    Some([x, y, z]) => format!(", at (x, y, z) = ({x:.6e}, {y:.6e}, {z:.6e}) m"),
                    _ => String::new(),
                };
                Err(format!(
                    "{e}{at} (t = {:.6e} s); the last good step is {}",
                    (self.steps() + 1) as f64 * self.setup.dt,
                    self.steps()
                ))
            }
        }
    }

    /// The stepper underneath, for the recorder of [`crate::run::drive`].
    pub(crate) fn stepper(&mut self) -> &mut dyn Stepper {
        self.stepper
    }

    /// Sets the largest speed so far (a resumed run's).
    pub(crate) fn set_max_speed(&mut self, v: f64) {
        self.max_speed = v;
    }
}

/// [`Run::open`] for an SPH case, at the tier [`dispatch`] picks.
/// The opening gives its body the run exactly once; were it not so, the caller gets this error.
fn called_twice() -> RunError {
    RunError::Io("internal: the run's body was not called exactly once".into())
}

struct Open<F>(F);

impl<R, F: FnOnce(&mut Run<'_>) -> Result<R, RunError>> Tiered for Open<F> {
    type Out = R;
    fn go<T: Real, const D: usize, const N: usize, const E: usize>(self, s: &Setup) -> Result<R, RunError> {
        with_solver::<T, D, N, E, _>(s, |mut solver, h0, lat| {
            set_initial(s, &mut solver)?;
            let mut sph = SphRun::new(s, solver, h0, &lat)?;
            (self.0)(&mut Run::new(s, &mut sph))
        })
    }
}

/// [`Run::open`] for a Newmark bar with `N` nodes at most.
fn open_newmark<T: Real, const N: usize, R>(s: &Setup, body: impl FnOnce(&mut Run<'_>) -> Result<R, RunError>) -> Result<R, RunError> {
    let bar = newmark_bar::<T>(s, "Newmark runs the bar only")?;
    let mut ws = zeroed::<tsph::NewmarkWorkspace<T, N>>()?;
    let nm = tsph::Newmark::new(bar, &mut ws).map_err(|e| setup_error("setting up Newmark failed", e))?;
    let probes = s.probes.iter().map(|p| (p.field, T::of(p.x[0]))).collect();
    body(&mut Run::new(s, &mut NewmarkRun { nm, probes }))
}
