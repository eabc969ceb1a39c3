//! Writes the specimen's four TSPH operators (the weights `tsph bench` steps with), its material,
//! boundary conditions and the state after a number of steps, for the NumPy/SciPy peer baseline
//! `tools/scipy_peer.py` (docs/performance.md, "Peer baseline").
//!
//! ```sh
//! cargo run --release --example dump_operators -- 81 161 20 /tmp/spec81.txt
//! ```
//!
//! Arguments: `nx ny steps file`. The lattice, time step and kernel are those of the bench
//! workload `specimen_NXxNY` (`dt = 4e-5 * 20 / (nx - 1)`, the case file's material and loading).
//! The file is plain text, one array per line: `name count v0 v1 ...`.

use std::fmt::Write as _;
use tsph::operator::{GradientOp, InterpolationOp};
use tsph::{cases, Component, Kernel, Material, Model, Perzyna, Set, Solver, TimeFunction, Workspace};

const N: usize = 201 * 401;
const E: usize = 4 * N;

fn line(o: &mut String, name: &str, v: impl IntoIterator<Item = f64>) {
    let v: Vec<f64> = v.into_iter().collect();
    let _ = write!(o, "{name} {}", v.len());
    for x in v {
        // Shortest representation that reads back to the same f64.
        let _ = write!(o, " {x:?}");
    }
    o.push('\n');
}

fn interp(o: &mut String, name: &str, op: &InterpolationOp<f64, N, E>) {
    let s = &op.stencil;
    let mut ptr = vec![0.0];
    let (mut ix, mut w) = (Vec::new(), Vec::new());
    for i in 0..s.targets() {
        let (a, b) = s.row(i);
        ix.extend(a.iter().map(|&j| j as f64));
        w.extend(b.iter().copied());
        ptr.push(ix.len() as f64);
    }
    line(o, &format!("{name}.ptr"), ptr);
    line(o, &format!("{name}.index"), ix);
    line(o, &format!("{name}.weight"), w);
}

fn grad(o: &mut String, name: &str, op: &GradientOp<f64, 2, N, E>) {
    let s = &op.stencil;
    let mut ptr = vec![0.0];
    let (mut ix, mut wx, mut wy, mut ox, mut oy) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for i in 0..s.targets() {
        let (a, b) = s.row(i);
        ix.extend(a.iter().map(|&j| j as f64));
        wx.extend(b.iter().map(|g| g[0]));
        wy.extend(b.iter().map(|g| g[1]));
        ptr.push(ix.len() as f64);
        ox.push(op.own[i][0]);
        oy.push(op.own[i][1]);
    }
    line(o, &format!("{name}.ptr"), ptr);
    line(o, &format!("{name}.index"), ix);
    line(o, &format!("{name}.wx"), wx);
    line(o, &format!("{name}.wy"), wy);
    line(o, &format!("{name}.ownx"), ox);
    line(o, &format!("{name}.owny"), oy);
}

fn main() -> Result<(), tsph::Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (nx, ny, steps, file) = match &args[..] {
        [a, b, c, d] => match (a.parse::<usize>(), b.parse::<usize>(), c.parse::<u64>()) {
            (Ok(a), Ok(b), Ok(c)) => (a, b, c, d.clone()),
            _ => usage(),
        },
        _ => usage(),
    };
    if nx * ny > N {
        eprintln!("at most {N} particles");
        std::process::exit(2);
    }
    let material = Material {
        density: 2000.0,
        young: 8e7,
        poisson: 0.3,
        model: Model::Perzyna(Perzyna { yield_stress: 5e5, hardening: -8e6, fluidity: 25.0, exponent: 1.0, residual_yield: 1e5 }),
    };
    let dt = 4e-5 * 20.0 / (nx - 1) as f64;
    let problem = cases::specimen(0.5, 1.0, nx, ny, material, 1.0, 8e-3, dt, Kernel::default())?;
    let (lat, h0, k) = (problem.lattice, problem.h0(), problem.kernel);
    let mut o = String::new();
    line(&mut o, "nx", [nx as f64]);
    line(&mut o, "ny", [ny as f64]);
    line(&mut o, "dt", [dt]);
    let m = material.moduli();
    line(&mut o, "material", [material.density, material.young, m.lam, m.g, 5e5, -8e6, 25.0, 1.0, 1e5]);
    {
        let mut op = Box::new(InterpolationOp::<f64, N, E>::new());
        op.build(&lat, Set::Real, Set::Virtual, h0, k.interpolation)?;
        interp(&mut o, "r2v", &op);
        op.build(&lat, Set::Virtual, Set::Real, h0, k.interpolation)?;
        interp(&mut o, "v2r", &op);
        let mut g = Box::new(GradientOp::<f64, 2, N, E>::new());
        g.build(&lat, Set::Real, Set::Virtual, h0, k.gradient)?;
        grad(&mut o, "r2v_grad", &g);
        g.build(&lat, Set::Virtual, Set::Real, h0, k.gradient)?;
        grad(&mut o, "v2r_grad", &g);
    }
    // Conditions in order: kind (0 velocity, 1 stress), component, constant value or pulse
    // (value, duration; duration < 0 for a constant).
    let b = &problem.boundary;
    let mut conds = Vec::new();
    for c in b.conditions() {
        let (kind, comp) = match c.component {
            Component::Velocity(a) => (0.0, a as f64),
            Component::Stress(s) => (1.0, s as f64),
            _ => unreachable!("the specimen has no absorbing face nor body surface"),
        };
        let (v, d) = match c.value {
            TimeFunction::Constant(v) => (v, -1.0),
            TimeFunction::Pulse { value, duration } => (value, duration),
            _ => unreachable!("the specimen's loading is a pulse"),
        };
        conds.extend([kind, comp, v, d]);
    }
    line(&mut o, "conditions", conds);
    line(&mut o, "mask", (0..lat.len(Set::Real)).map(|i| b.mask_of(&lat, i) as f64));
    let mut ws = Workspace::<f64, 2, N, E>::boxed();
    let mut solver = Solver::new(problem, &mut ws)?;
    // Row classes (src/rows.rs) of the four operators: (classes, class entries) against pairs.
    eprintln!("{nx} x {ny}: row classes (classes, entries) {:?}, pairs {:?}", solver.operator_classes(), solver.operator_entries());
    for _ in 0..steps {
        solver.step()?;
    }
    line(&mut o, "steps", [steps as f64]);
    let r = solver.real();
    for c in 0..4 {
        line(&mut o, &format!("final.s{c}"), r.iter().map(|f| f.s[c]));
    }
    for c in 0..2 {
        line(&mut o, &format!("final.v{c}"), r.iter().map(|f| f.v[c]));
    }
    line(&mut o, "final.evp", r.iter().map(|f| f.evp));
    if let Err(e) = std::fs::write(&file, o) {
        eprintln!("{file}: {e}");
        std::process::exit(1);
    }
    Ok(())
}

fn usage() -> ! {
    eprintln!("usage: dump_operators NX NY STEPS FILE");
    std::process::exit(2);
}
