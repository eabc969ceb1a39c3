//! The paper's elastic bar (section 4.1.1) with the core alone: size the workspace, run to
//! 12 ms, print the stress at the fixed end against the exact solution.
//!
//! ```sh
//! cargo run --release --example bar
//! ```
//!
//! A 1 m bar of 100 real particles (`rho = 2000 kg/m^3`, `E = 8e7 Pa`, so `c = 200 m/s`),
//! pushed at `x = 0` with 1 m/s for 2.5 ms, fixed at `x = L`. The exact wall stress (d'Alembert)
//! is 0 until the front arrives at `L / c = 5 ms`, then `-2 rho c v0 = -8e5 Pa` (the pulse
//! doubled by the reflection) for 2.5 ms, then 0 until the pulse returns from the pushed end,
//! which is free again, at 15 ms. The relative L1 error it prints is the one
//! `tsph run host/cases/bar_elastic.toml` reports for `sigma_L` (0.018).

use tsph::{cases, Kernel, Material, Model, Solver, Workspace};

/// Capacities: 100 particles per set and room for 256 neighbour pairs per operator.
const N: usize = 100;
const E: usize = 256;

fn main() -> Result<(), tsph::Error> {
    let material = Material { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic };
    let (v0, pulse) = (1.0, 2.5e-3);
    let problem = cases::bar(1.0, N, material, v0, pulse, 5e-5, Kernel::default())?;

    // What the problem needs, before anything is built.
    let need = problem.requirements()?;
    println!(
        "needs {} particles per set, {:?} entries per operator: a workspace of {} bytes (this one: {})",
        need.particles,
        need.operator_entries,
        need.workspace_bytes::<f64, 1>(),
        tsph::workspace_bytes::<f64, 1>(N, E)
    );
    assert!(need.fits::<N, E>(), "raise N or E to {} / {}", need.particles, need.entries);

    let mut ws = Workspace::<f64, 1, N, E>::boxed();
    let mut solver = Solver::new(problem, &mut ws)?;
    let c = material.wave_speed(1); // sqrt(E / rho) = 200 m/s
    let exact = |t: f64| {
        let arrive = 1.0 / c;
        if t >= arrive && t < arrive + pulse {
            -2.0 * material.density * c * v0
        } else {
            0.0
        }
    };
    // A sample that falls exactly on a jump is compared with the mean of the two sides.
    let reference = |t: f64| 0.5 * (exact(t - 1e-9) + exact(t + 1e-9));
    println!("{:>8} {:>12} {:>12}", "t [ms]", "sigma(L) [Pa]", "exact [Pa]");
    let (mut err, mut norm) = (0.0, 0.0);
    while solver.time() < 12e-3 - 1e-12 {
        solver.step()?;
        let t = solver.time();
        let s = solver.real().get(N - 1).map_or(0.0, |f| f.s[0]);
        err += (s - reference(t)).abs();
        norm += reference(t).abs();
        if solver.steps() % 10 == 0 {
            println!("{:>8.2} {:>12.0} {:>12.0}", t * 1e3, s, reference(t));
        }
    }
    println!("relative L1 error of sigma(L, t) over 0-12 ms: {:.4}", err / norm);
    Ok(())
}
