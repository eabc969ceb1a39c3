//! The paper's 2D specimen (section 4.2) with the core alone: a plane-strain half specimen
//! shocked on its top face, where a shear band forms from corner A. Prints the band figures.
//!
//! ```sh
//! cargo run --release --example specimen            # the paper's 21 x 41 lattice
//! cargo run --release --example specimen -- 201 401  # a finer one, sized from the API
//! ```
//!
//! The figures are those `tsph run host/cases/specimen_2d.toml` writes to `summary.json`
//! (`band`), computed the same way: `angle_deg` is the direction from A = `(width, 0)` along
//! which the mean equivalent viscoplastic strain is largest, over rays of one length (the
//! longest that stays inside the body at every angle), scanned from 10 to 80 degrees every
//! 0.5 degree; `contrast` is that mean over the best mean 20 degrees or more away;
//! `width_at_quarter_height` counts the particles of the row `y = 0.25 m` above half the row's
//! largest value. On the paper's lattice the host reports 41.5 degrees, contrast 1.78, 0.20 m.

use tsph::{cases, Kernel, Material, Model, Perzyna, Set, Solver, Workspace};

/// Capacities: room for the 201 x 401 lattice (80 601 particles, four neighbour pairs per
/// particle and operator: about 53 MB, on the heap).
const N: usize = 201 * 401;
const E: usize = 4 * N;

fn main() -> Result<(), tsph::Error> {
    let args: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let (nx, ny) = match args[..] {
        [nx, ny] => (nx, ny),
        _ => (21, 41),
    };
    let (width, height) = (0.5, 1.0);
    let material = Material {
        density: 2000.0,
        young: 8e7,
        poisson: 0.3,
        model: Model::Perzyna(Perzyna {
            yield_stress: 5e5,
            hardening: -8e6, // H = -E/10: softening
            fluidity: 25.0,
            exponent: 1.0,
            residual_yield: 1e5, // 20 % of the yield stress
        }),
    };
    // The paper's dt = 4e-5 s on the 21 x 41 lattice, scaled with the spacing.
    let dt = 4e-5 * 20.0 / (nx - 1) as f64;
    let problem = cases::specimen(width, height, nx, ny, material, 1.0, 8e-3, dt, Kernel::default())?;

    let need = problem.requirements()?;
    println!(
        "{nx} x {ny}: {} real and {} virtual particles, {:?} entries per operator, {:.1} MB of workspace",
        need.real,
        need.virtual_particles,
        need.operator_entries,
        need.workspace_bytes::<f64, 2>() as f64 / 1e6
    );
    if !need.fits::<N, E>() {
        eprintln!("too large for this example's capacities N = {N}, E = {E}");
        std::process::exit(2);
    }

    let mut ws = Workspace::<f64, 2, N, E>::boxed(); // zeroed in place, never on the stack
    let mut solver = Solver::new(problem, &mut ws)?;
    while solver.time() < 10e-3 - 1e-12 {
        solver.step()?;
    }
    let lattice = &solver.problem().lattice;
    let evp: Vec<f64> = solver.real().iter().map(|f| f.evp).collect();
    let h = lattice.spacing();
    let at = |x: f64, y: f64| bilinear(&evp, [nx, ny], h, [x, y]);

    // Direction scan from A = (width, 0) over rays of one length.
    let len = (width / 10f64.to_radians().cos()).min(height / 80f64.to_radians().sin());
    let step = 0.25 * h[0].min(h[1]);
    let samples = (len / step).floor() as usize;
    let scan: Vec<(f64, f64)> = (20..=160)
        .map(|k| {
            let th = k as f64 * 0.5;
            let (c, s) = (th.to_radians().cos(), th.to_radians().sin());
            let sum: f64 = (0..=samples).map(|q| at(width - q as f64 * step * c, q as f64 * step * s)).sum();
            (th, sum / (samples + 1) as f64)
        })
        .collect();
    let (angle, best) = scan.iter().fold((0.0, f64::MIN), |a, &(t, v)| if v > a.1 { (t, v) } else { a });
    let rival = scan.iter().filter(|(t, _)| (t - angle).abs() >= 20.0).map(|x| x.1).fold(0.0, f64::max);
    let row = ((0.25 * height / h[1]).round() as usize).min(ny - 1);
    let row_vals: Vec<f64> = (0..nx).map(|i| evp[lattice.linear_index(Set::Real, &[i, row])]).collect();
    let row_max = row_vals.iter().copied().fold(0.0, f64::max);
    let wide = row_vals.iter().filter(|&&v| row_max > 0.0 && v > 0.5 * row_max).count();

    println!("band at t = {:.1} ms:", solver.time() * 1e3);
    println!("  angle_deg               {angle:.1}");
    println!("  contrast                {:.2}", best / rival);
    println!("  width_at_quarter_height {:.3} m", wide as f64 * h[0]);
    println!("  evp_max                 {:.3}", evp.iter().copied().fold(0.0, f64::max));
    Ok(())
}

/// Bilinear interpolation of a lattice field (row-major, `x` fastest) at a point, clamped to the
/// body.
fn bilinear(f: &[f64], [nx, ny]: [usize; 2], h: [f64; 2], p: [f64; 2]) -> f64 {
    let gx = (p[0] / h[0]).clamp(0.0, (nx - 1) as f64);
    let gy = (p[1] / h[1]).clamp(0.0, (ny - 1) as f64);
    let (i, j) = ((gx.floor() as usize).min(nx - 2), (gy.floor() as usize).min(ny - 2));
    let (a, b) = (gx - i as f64, gy - j as f64);
    let v = |i: usize, j: usize| f[i + nx * j];
    (1.0 - a) * (1.0 - b) * v(i, j) + a * (1.0 - b) * v(i + 1, j) + (1.0 - a) * b * v(i, j + 1) + a * b * v(i + 1, j + 1)
}
