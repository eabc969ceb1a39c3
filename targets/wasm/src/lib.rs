//! The tsph core as a WASM module: plain `extern "C"` exports, no bindings generator.
//!
//! ```text
//! tsph_run_bar(length, particles, density, young, perzyna, yield_stress, hardening, fluidity,
//!              exponent, residual_yield, v0, duration, dt, end, h_over_dx, monotone) -> i32
//!     runs the bar of section 4.1 (pushed at x = 0 with v0 for t < duration, fixed at x = L),
//!     with the paper's scheme (monotone = 0) or the limited one (monotone = 1, `Limiter::MONOTONE`);
//!     0 on success, a negative code on error (see `code`)
//! tsph_checksum() -> u64         history checksum (FNV-1a 64, as summary.json), a BigInt in JS
//! tsph_steps() -> u64            steps taken
//! tsph_history_ptr() -> *f64     rows of [sigma(L,t), v(L/2,t)], from t = 0, one per step
//! tsph_history_len() -> usize    number of f64 in the history
//! ```
//!
//! Probes and checksum are those of the host's `history.csv`: sigma_L, then v_mid, at t = 0
//! and after every step.

#![no_std]

use tsph::{Checksum, Error, Field, Kernel, Material, Model, Perzyna, Probe, Real, Solver, Workspace};

/// Particles per set.
const N: usize = 4096;
/// Operator entries.
const E: usize = 2 * N + 16;
/// History capacity (f64 values: two per row).
const H: usize = 1 << 17;

struct State {
    ws: Workspace<f64, 1, N, E>,
    history: [f64; H],
    len: usize,
    checksum: u64,
    steps: u64,
}

static mut STATE: State = State {
    ws: Workspace::new(),
    history: [0.0; H],
    len: 0,
    checksum: 0,
    steps: 0,
};

fn state() -> &'static mut State {
    // SAFETY: wasm32 modules run on one thread and these exports are not reentrant, so there is
    // never more than one live reference to STATE.
    unsafe { &mut *core::ptr::addr_of_mut!(STATE) }
}

#[cfg(target_arch = "wasm32")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    core::arch::wasm32::unreachable()
}

/// Error codes returned by `tsph_run_bar`.
fn code(e: Error) -> i32 {
    match e {
        Error::OutOfRange { .. } => -1,
        Error::NonFinite { .. } => -2,
        Error::Capacity { .. } => -3,
        Error::IllConditioned { .. } => -4,
        Error::NonFiniteState { .. } => -5,
        Error::YieldExhausted { .. } => -6,
        Error::Invalid { .. } => -7,
        Error::NotConverged { .. } => -8,
    }
}

#[allow(clippy::too_many_arguments)]
fn run(
    s: &mut State,
    length: f64,
    particles: u32,
    material: Material<f64>,
    v0: f64,
    duration: f64,
    dt: f64,
    end: f64,
    h_over_dx: f64,
    limiter: tsph::Limiter,
) -> Result<(), Error> {
    s.len = 0;
    s.steps = 0;
    let kernel = Kernel {
        h_over_dx,
        ..Kernel::default()
    };
    let mut problem = tsph::cases::bar(length, particles as usize, material, v0, duration, dt, kernel)?;
    problem.limiter = limiter;
    let steps = tsph::cases::steps_for(end, dt)?;
    if 2 * (steps as usize + 1) > H {
        return Err(Error::Capacity {
            what: "history values",
            needed: 2 * (steps as usize + 1),
            capacity: H,
        });
    }
    let h0 = problem.h0();
    let lat = problem.lattice;
    let probes = [
        Probe::new(&lat, Field::Stress(0), &[length], h0)?,
        Probe::new(&lat, Field::Velocity(0), &[0.5 * length], h0)?,
    ];
    let (ws, history) = (&mut s.ws, &mut s.history);
    let mut solver = Solver::new(problem, ws)?;
    let mut sum = Checksum::new();
    let mut len = 0;
    let mut sample = |solver: &Solver<f64, 1, N, E>, sum: &mut Checksum| {
        for p in &probes {
            let x = p.sample(solver.real()).f64();
            sum.push(x);
            if let Some(h) = history.get_mut(len) {
                *h = x;
            }
            len += 1;
        }
    };
    sample(&solver, &mut sum);
    let mut result = Ok(());
    for _ in 0..steps {
        if let Err(e) = solver.step() {
            result = Err(e);
            break;
        }
        sample(&solver, &mut sum);
    }
    s.steps = solver.steps();
    s.len = len;
    s.checksum = sum.value();
    result
}

/// Runs a bar case; see the module docs.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub extern "C" fn tsph_run_bar(
    length: f64,
    particles: u32,
    density: f64,
    young: f64,
    perzyna: u32,
    yield_stress: f64,
    hardening: f64,
    fluidity: f64,
    exponent: f64,
    residual_yield: f64,
    v0: f64,
    duration: f64,
    dt: f64,
    end: f64,
    h_over_dx: f64,
    monotone: u32,
) -> i32 {
    let model = if perzyna != 0 {
        Model::Perzyna(Perzyna {
            yield_stress,
            hardening,
            fluidity,
            exponent,
            residual_yield,
        })
    } else {
        Model::Elastic
    };
    let material = Material {
        density,
        young,
        poisson: 0.0,
        model,
    };
    let limiter = if monotone != 0 { tsph::Limiter::MONOTONE } else { tsph::Limiter::None };
    match run(state(), length, particles, material, v0, duration, dt, end, h_over_dx, limiter) {
        Ok(()) => 0,
        Err(e) => code(e),
    }
}

/// History checksum of the last run.
#[unsafe(no_mangle)]
pub extern "C" fn tsph_checksum() -> u64 {
    state().checksum
}

/// Steps taken by the last run.
#[unsafe(no_mangle)]
pub extern "C" fn tsph_steps() -> u64 {
    state().steps
}

/// Address of the history buffer (`[sigma_L, v_mid]` per row).
#[unsafe(no_mangle)]
pub extern "C" fn tsph_history_ptr() -> *const f64 {
    state().history.as_ptr()
}

/// Number of f64 values in the history.
#[unsafe(no_mangle)]
pub extern "C" fn tsph_history_len() -> usize {
    state().len
}
