//! The tsph core on a Cortex-M4F: runs the paper's elastic bar and Perzyna N = 0 bar (section
//! 4.1) in f64 with the storage in statics, prints each case's history checksum over
//! semihosting, and exits with status 0 only if every checksum equals the host's. Then runs the
//! elastic bar in f32 (the M4F's hardware FPU) and reports its L1 deviation from the f64 run and
//! from the analytical solution.
//!
//! Run (QEMU): `cargo run --release` in this directory, with the host's checksums in
//! `TSPH_EXPECTED` or `TSPH_HOST_OUT` at build time (see build.rs and `.ci/run`).

#![no_std]
#![no_main]

use cortex_m as _;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use tsph::{Checksum, Field, Kernel, Material, Model, Perzyna, Probe, Real, Solver, Workspace};

/// One case as read from `host/cases/<name>.toml` by build.rs.
pub struct Case {
    name: &'static str,
    length: f64,
    particles: usize,
    density: f64,
    young: f64,
    perzyna: bool,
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
    /// The limited scheme (`Limiter::MONOTONE`) instead of the paper's.
    monotone: bool,
    expected: u64,
}

include!(concat!(env!("OUT_DIR"), "/cases.rs"));

/// Particles per set.
const N: usize = MAX_PARTICLES;
/// Operator row-class entries (`tsph::rows`): a 1D lattice has the left end's, the interior's
/// and the right end's class per operator, a few neighbours each (the bars need 6).
const E: usize = 32;

/// The workspace of the f64 runs: both schemes, so with the limiter's storage (`L = N`, the
/// default).
type Ws<T> = Workspace<T, 1, N, E>;
/// The workspace of the f32 run: the paper's scheme only, so without the limiter's storage
/// (`L = 0`; a limited case in it would be a capacity error).
type Ws32 = Workspace<f32, 1, N, E, 0>;

/// What one run gives: checksum, steps, and the wall stress history.
struct Run {
    checksum: u64,
    steps: u64,
}

#[cfg(not(feature = "panic-never"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

#[cfg(feature = "panic-never")]
use panic_never as _;

/// Runs `c` in scalar type `T`, hashing the probe samples exactly as the host does (sigma_L,
/// then v_mid, at t = 0 and after every step), and keeping sigma_L in `wall`.
fn run<T: Real, const L: usize>(c: &Case, ws: &mut Workspace<T, 1, N, E, L>, wall: &mut [f64; MAX_ROWS]) -> Result<Run, tsph::Error> {
    let model = if c.perzyna {
        Model::Perzyna(Perzyna {
            yield_stress: T::of(c.yield_stress),
            hardening: T::of(c.hardening),
            fluidity: T::of(c.fluidity),
            exponent: T::of(c.exponent),
            residual_yield: T::of(c.residual_yield),
        })
    } else {
        Model::Elastic
    };
    let material = Material {
        density: T::of(c.density),
        young: T::of(c.young),
        poisson: T::ZERO,
        model,
    };
    let kernel = Kernel {
        h_over_dx: T::of(c.h_over_dx),
        ..Kernel::default()
    };
    let mut problem = tsph::cases::bar(
        T::of(c.length),
        c.particles,
        material,
        T::of(c.v0),
        T::of(c.duration),
        T::of(c.dt),
        kernel,
    )?;
    problem.limiter = if c.monotone { tsph::Limiter::MONOTONE } else { tsph::Limiter::None };
    let h0 = problem.h0();
    let lat = problem.lattice;
    let steps = tsph::cases::steps_for(c.end, c.dt)?;
    let mut solver = Solver::new(problem, ws)?;
    let probes = [
        Probe::new(&lat, Field::Stress(0), &[T::of(c.length)], h0)?,
        Probe::new(&lat, Field::Velocity(0), &[T::of(0.5 * c.length)], h0)?,
    ];
    let mut sum = Checksum::new();
    let mut row = 0usize;
    let mut sample = |solver: &Solver<T, 1, N, E, L>, sum: &mut Checksum| {
        for (k, p) in probes.iter().enumerate() {
            let x = p.sample(solver.real()).f64();
            sum.push(x);
            if k == 0 {
                if let Some(w) = wall.get_mut(row) {
                    *w = x;
                }
            }
        }
        row += 1;
    };
    sample(&solver, &mut sum);
    for _ in 0..steps {
        solver.step()?;
        sample(&solver, &mut sum);
    }
    Ok(Run {
        checksum: sum.value(),
        steps: solver.steps(),
    })
}

/// Exact wall stress of the elastic bar (d'Alembert with reflections: `-2 Z sum_k g(t - (2k+1)
/// L/c)`), averaged over the two sides of a jump as the host's metrics do.
fn exact_wall(c: &Case, t: f64) -> f64 {
    let cw = libm::sqrt(c.young / c.density);
    let z = c.density * cw;
    let g = |tau: f64| if tau >= 0.0 && tau < c.duration { c.v0 } else { 0.0 };
    let at = |t: f64| {
        let mut s = 0.0;
        let mut k = 0.0;
        while t - (2.0 * k + 1.0) * c.length / cw >= 0.0 {
            s += g(t - (2.0 * k + 1.0) * c.length / cw);
            k += 1.0;
        }
        -2.0 * z * s
    };
    let eps = 1e-9 * c.end;
    0.5 * (at(t - eps) + at(t + eps))
}

fn fail(what: &str, e: tsph::Error) -> ! {
    // Only integers and strings are printed: no float formatting code in the binary.
    let _ = e;
    hprintln!("error: {} failed", what);
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

#[entry]
fn main() -> ! {
    let Some(ws64) = cortex_m::singleton!(: Ws<f64> = Ws::new()) else {
        fail("workspace", tsph::Error::Invalid { what: "workspace" })
    };
    let Some(wall64) = cortex_m::singleton!(: [f64; MAX_ROWS] = [0.0; MAX_ROWS]) else {
        fail("history", tsph::Error::Invalid { what: "history" })
    };
    hprintln!("tsph on Cortex-M4F: workspace f64 {} bytes, f32 {} bytes", core::mem::size_of::<Ws<f64>>(), core::mem::size_of::<Ws32>());
    let mut ok = true;
    for c in CASES {
        let r = match run::<f64, N>(c, ws64, wall64) {
            Ok(r) => r,
            Err(e) => fail(c.name, e),
        };
        let good = r.checksum == c.expected;
        ok &= good;
        hprintln!(
            "case={} steps={} checksum=0x{:016x} expected=0x{:016x} {}",
            c.name,
            r.steps,
            r.checksum,
            c.expected,
            if good { "match" } else { "MISMATCH" }
        );
        let stride = (r.steps as usize / 6).max(1);
        let mut k = 0;
        while k <= r.steps as usize {
            hprintln!("  sigma(L, t = {} us) = {} Pa", (k as f64 * c.dt * 1e6) as i64, wall64[k.min(MAX_ROWS - 1)] as i64);
            k += stride;
        }
    }
    // f32 on the FPU: the elastic bar again, with the paper's scheme.
    if let Some(c) = CASES.iter().find(|c| !c.perzyna && !c.monotone) {
        let Some(ws32) = cortex_m::singleton!(: Ws32 = Ws32::new()) else {
            fail("workspace", tsph::Error::Invalid { what: "workspace" })
        };
        let Some(wall32) = cortex_m::singleton!(: [f64; MAX_ROWS] = [0.0; MAX_ROWS]) else {
            fail("history", tsph::Error::Invalid { what: "history" })
        };
        let r64 = match run::<f64, N>(c, ws64, wall64) {
            Ok(r) => r,
            Err(e) => fail(c.name, e),
        };
        let r32 = match run::<f32, 0>(c, ws32, wall32) {
            Ok(r) => r,
            Err(e) => fail(c.name, e),
        };
        let rows = (r64.steps as usize + 1).min(MAX_ROWS);
        let (mut d, mut n64, mut da, mut na) = (0.0, 0.0, 0.0, 0.0);
        let mut d64a = 0.0;
        for k in 0..rows {
            let t = k as f64 * c.dt;
            let exact = exact_wall(c, t);
            d += libm::fabs(wall32[k] - wall64[k]);
            n64 += libm::fabs(wall64[k]);
            da += libm::fabs(wall32[k] - exact);
            d64a += libm::fabs(wall64[k] - exact);
            na += libm::fabs(exact);
        }
        hprintln!(
            "f32 {}: checksum=0x{:016x}; L1(f32 - f64)/L1(f64) = {} ppb; L1 vs analytical: f32 {} ppm, f64 {} ppm",
            c.name,
            r32.checksum,
            (1e9 * d / n64) as i64,
            (1e6 * da / na) as i64,
            (1e6 * d64a / na) as i64
        );
    }
    if ok {
        hprintln!("all checksums match the host");
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        hprintln!("checksum mismatch");
        debug::exit(debug::EXIT_FAILURE);
    }
    loop {
        cortex_m::asm::wfi();
    }
}
