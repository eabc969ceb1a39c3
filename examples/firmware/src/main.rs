//! The tsph core used as a user's crate would use it, with one source for two places:
//!
//! - **firmware** (`thumbv7em-none-eabihf`, no `std`, no allocator): the paper's elastic bar in
//!   `f32` with its workspace in a `static` (zero-initialised, in `.bss`), taken once through
//!   `static_cell::ConstStaticCell` without `unsafe`; prints the wall stress over semihosting
//!   and exits 0 if it is the exact value within 2 %.
//! - **host** (`std`, the core's `alloc` feature): the same bar, then the 201 x 401 specimen with
//!   its workspace sized from the API (`Problem::requirements`, `workspace_bytes`) and allocated
//!   zeroed on the heap (`Workspace::boxed`, no `unsafe`), run for a few steps.
//!
//! ```sh
//! cargo run --release                                             # host
//! cargo build --release --target thumbv7em-none-eabihf            # firmware
//! cargo run --release --target thumbv7em-none-eabihf              # firmware under QEMU
//! ```

#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]
#![forbid(unsafe_code)]

use tsph::{cases, Kernel, Material, Model, Problem, Solver, Workspace};

/// The bar's capacities: 100 particles per set, room for 200 row-class entries per operator (the
/// bar needs 6, `Problem::requirements`; the host part checks that they fit).
const BAR_N: usize = 100;
const BAR_E: usize = 200;
/// The bar's workspace: `f32`, the M4F's hardware floating point; the paper's scheme only, so
/// without the limiter's storage (`L = 0`, the fifth parameter; the default `L = N` also holds
/// `Limiter::MONOTONE`).
type BarWorkspace = Workspace<f32, 1, BAR_N, BAR_E, 0>;
/// Its size, known at compile time: `159 N + 80 E + 200` bytes in `f64` without the limiter's
/// storage, about half in `f32` (`E` counts row-class entries; 200 is far more than the bar
/// needs, see `tsph::rows`).
const BAR_BYTES: usize = tsph::workspace_bytes_with::<f32, 1>(BAR_N, BAR_E, 0);
const _: () = assert!(BAR_BYTES <= 32 * 1024, "the bar's workspace must fit in 32 KiB of RAM");

/// The exact wall stress on the reflected plateau: `-2 rho c v0 = -8e5 Pa`.
const PLATEAU: f32 = -8e5;

/// The paper's elastic bar (section 4.1.1): 1 m, pushed at `x = 0` with 1 m/s for 2.5 ms, fixed
/// at `x = L`, TSPH with `dt = 5e-5 s`.
fn bar() -> Result<Problem<f32, 1>, tsph::Error> {
    let m = Material { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic };
    cases::bar(1.0, BAR_N, m, 1.0, 2.5e-3, 5e-5, Kernel::default())
}

/// Runs the bar to 6 ms (on the reflected plateau) and returns the wall stress [Pa].
fn wall_stress(ws: &mut BarWorkspace) -> Result<f32, tsph::Error> {
    let mut solver = Solver::new(bar()?, ws)?;
    for _ in 0..120 {
        solver.step()?;
    }
    Ok(solver.real().last().map_or(0.0, |f| f.s[0]))
}

/// True if `s` is the plateau within 2 % (the dispersive ripple of the scheme at Courant
/// number 0.99 is 5.7 % at the front; on the plateau the error is 0.35 %).
fn on_plateau(s: f32) -> bool {
    (s - PLATEAU).abs() < 0.02 * -PLATEAU
}

#[cfg(target_os = "none")]
mod firmware {
    use super::*;
    use cortex_m as _;
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hprintln};
    use static_cell::ConstStaticCell;

    /// The workspace, zero-initialised at compile time (`Workspace::new` is a `const fn`):
    /// it lives in `.bss`, never on the stack.
    static WORKSPACE: ConstStaticCell<BarWorkspace> = ConstStaticCell::new(Workspace::new());

    #[entry]
    fn main() -> ! {
        let ok = match WORKSPACE.try_take() {
            // `&'static mut`, handed out once.
            Some(ws) => match wall_stress(ws) {
                Ok(s) => {
                    hprintln!("tsph firmware: {} bytes of static workspace, sigma(L, 6 ms) = {} Pa", BAR_BYTES, s as i32);
                    on_plateau(s)
                }
                Err(_) => false,
            },
            None => false,
        };
        debug::exit(if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
        loop {
            cortex_m::asm::wfi();
        }
    }

    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::wfi();
        }
    }
}

/// Capacities for the 201 x 401 specimen: 80 601 particles per set and five neighbour pairs
/// per particle and operator (the operators need about four; `requirements` says exactly).
#[cfg(not(target_os = "none"))]
const SPEC_N: usize = 201 * 401;
#[cfg(not(target_os = "none"))]
const SPEC_E: usize = 5 * SPEC_N;

#[cfg(not(target_os = "none"))]
fn main() -> Result<(), tsph::Error> {
    // The bar, as on the firmware, with the workspace on the heap.
    let need = bar()?.requirements()?;
    assert!(need.fits_with::<BAR_N, BAR_E, 0>(), "the bar needs {need:?}");
    let s = wall_stress(&mut BarWorkspace::boxed())?;
    println!("bar: {BAR_BYTES} bytes of workspace, sigma(L, 6 ms) = {s:.0} Pa (exact {PLATEAU:.0})");
    if !on_plateau(s) {
        std::process::exit(1);
    }

    // The paper's specimen (section 4.2) on a 201 x 401 lattice, sized from the API.
    let m = Material { density: 2000.0, young: 8e7, poisson: 0.3, model: Model::Elastic };
    let specimen = cases::specimen(0.5, 1.0, 201, 401, m, 1.0, 8e-3, 4e-6, Kernel::default())?;
    let need = specimen.requirements()?;
    println!(
        "specimen 201 x 401: needs N = {}, E = {} (row-class entries {:?}, neighbour pairs {:?} per operator): \
         {:.1} MB exactly; compiled in N = {SPEC_N}, E = {SPEC_E}: {:.1} MB",
        need.particles,
        need.entries,
        need.class_entries,
        need.operator_entries,
        need.workspace_bytes::<f64, 2>() as f64 / 1e6,
        tsph::workspace_bytes::<f64, 2>(SPEC_N, SPEC_E) as f64 / 1e6
    );
    if !need.fits::<SPEC_N, SPEC_E>() {
        eprintln!("the compiled-in capacities are too small");
        std::process::exit(1);
    }
    let mut ws = Workspace::<f64, 2, SPEC_N, SPEC_E>::boxed(); // zeroed in place on the heap
    let mut solver = Solver::new(specimen, &mut ws)?;
    let mut report = None;
    for _ in 0..20 {
        report = Some(solver.step()?);
    }
    let top = solver.real().last().map_or(0.0, |f| f.v[1]);
    println!(
        "specimen: {} steps to t = {:.2e} s, largest speed {:.3} m/s, top corner vy = {top} m/s",
        solver.steps(),
        solver.time(),
        report.map_or(0.0, |r| r.max_speed)
    );
    Ok(())
}
