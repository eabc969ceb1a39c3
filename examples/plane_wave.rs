//! A problem of your own with the core alone: face conditions built with [`tsph::Boundary`], a
//! load that is a Ricker wavelet, the monotone scheme, and a check against the exact answer.
//!
//! ```sh
//! cargo run --release --example plane_wave
//! ```
//!
//! A plane-strain block 0.5 m wide and 1 m high (21 x 41 real particles, `rho = 2000 kg/m^3`,
//! `E = 8e7 Pa`, `nu = 0.3`). Both sides are symmetry planes (no normal velocity, no shear), so
//! the block is a slice of a laterally infinite layer; the bottom is fixed; the top carries a
//! compressive normal traction `sigma_yy(t)`, a Ricker wavelet of 400 Hz peaking at 3 ms, without
//! shear. The exact solution is one-dimensional: a P wave at `c_p = sqrt(M / rho)`, `M = E (1 -
//! nu) / ((1 + nu)(1 - 2 nu))`, crossing the height `H` in `H / c_p = 4.3 ms`, doubled at the
//! fixed bottom: `sigma_yy(bottom, t) = 2 sigma_top(t - H / c_p)` until the wave reflected there
//! is back at the bottom after a second return trip (`3 H / c_p = 12.9 ms`). The example prints
//! the bottom stress against it and the relative L1 error over 0-10 ms: 0.083 on this lattice,
//! where the wavelet spans about 23 rows (the limiter flattens its peaks a little).

use tsph::{Boundary, Face, Kernel, Lattice, Limiter, Material, Method, Model, Problem, Set, Solver, TimeFunction, Workspace};

/// Capacities: 861 real and 800 virtual particles, up to 8 neighbour pairs per particle and operator.
const N: usize = 1024;
const E: usize = 8 * N;

fn main() -> Result<(), tsph::Error> {
    let (nx, ny, width, height) = (21, 41, 0.5, 1.0);
    let material = Material { density: 2000.0, young: 8e7, poisson: 0.3, model: Model::Elastic };
    let top = TimeFunction::Ricker { amplitude: -1e5, frequency: 400.0, delay: 3e-3 };

    // Face conditions: the builder's methods add one condition per prescribed component; where
    // faces meet, a later condition wins (the fixed bottom holds at the bottom corners).
    let mut boundary = Boundary::new();
    boundary
        .symmetry(Face::low(0), 2)? // x = 0: vx = 0, sxy = 0
        .symmetry(Face::high(0), 2)? // x = width
        .stress(Face::high(1), 1, top)? // y = height: syy (stress index 1) = the wavelet
        .stress(Face::high(1), 3, TimeFunction::Constant(0.0))? // and sxy (index 3) = 0
        .fixed(Face::low(1), 2)?; // y = 0: vx = vy = 0

    let lattice = Lattice::new([nx, ny], [width, height])?;
    let cp = material.wave_speed(2);
    let dy = height / (ny - 1) as f64;
    let problem = Problem {
        lattice,
        material,
        materials: tsph::Materials::new(),
        boundary,
        dt: 0.5 * dy / cp, // Courant number 0.5 of the P wave
        kernel: Kernel::default(),
        method: Method::Tsph,
        allow_unstable: false,
        limiter: Limiter::MONOTONE,
    };
    let need = problem.requirements()?;
    assert!(need.fits::<N, E>(), "raise N or E to {} / {}", need.particles, need.entries);

    let mut ws = Workspace::<f64, 2, N, E>::boxed();
    let mut solver = Solver::new(problem, &mut ws)?;
    let bottom = lattice.linear_index(Set::Real, &[nx / 2, 0]);
    let exact = |t: f64| 2.0 * top.at(t - height / cp);
    println!("{:>8} {:>14} {:>14}", "t [ms]", "syy bottom [Pa]", "exact [Pa]");
    let (mut err, mut norm) = (0.0, 0.0);
    while solver.time() < 10e-3 - 1e-12 {
        solver.step()?;
        let t = solver.time();
        let s = solver.real().get(bottom).map_or(0.0, |f| f.s[1]);
        err += (s - exact(t)).abs();
        norm += exact(t).abs();
        if solver.steps() % 20 == 0 {
            println!("{:>8.2} {:>14.0} {:>14.0}", t * 1e3, s, exact(t));
        }
    }
    println!("relative L1 error of syy(bottom, t) over 0-10 ms: {:.4}", err / norm);
    Ok(())
}
