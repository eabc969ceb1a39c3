//! Criterion benchmarks (wall time): time per step and setup time of the 1D bar, the 2D specimen
//! and scaled lattices, for TSPH and Taylor-Galerkin. For instruction counts that do not depend
//! on the machine's load, see docs/performance.md (`tsph bench` under callgrind).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use tsph::{cases, Diagonal, FemWorkspace, Kernel, Mass, Material, Method, Model, Perzyna, Problem, Solver, Workspace};

const N: usize = 1 << 20;
const E: usize = 8 * N;

/// A zeroed workspace directly on the heap (the core's `alloc` feature).
fn zeroed<W: tsph::Zeroable>() -> Box<W> {
    tsph::boxed_zeroed()
}

fn perzyna() -> Material<f64> {
    Material {
        density: 2000.0,
        young: 8e7,
        poisson: 0.3,
        model: Model::Perzyna(Perzyna {
            yield_stress: 5e5,
            hardening: -8e6,
            fluidity: 25.0,
            exponent: 1.0,
            residual_yield: 1e5,
        }),
    }
}

fn specimen(nx: usize, ny: usize, method: Method) -> Problem<f64, 2> {
    let dt = 4e-5 * 20.0 / (nx - 1) as f64 * if method == Method::Tsph { 1.0 } else { 0.5 };
    let mut p = cases::specimen(0.5, 1.0, nx, ny, perzyna(), 1.0, 8e-3, dt, Kernel::default()).unwrap();
    p.method = method;
    p
}

fn tg() -> Method {
    Method::TaylorGalerkin { mass: Mass::Consistent { tolerance: 1e-10, max_iterations: 200 }, diagonal: Diagonal::Up }
}

fn steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.sample_size(10);
    let bar = cases::bar(1.0, 100, Material { poisson: 0.0, ..perzyna() }, 1.0, 2.5e-3, 5e-5, Kernel::default()).unwrap();
    let mut ws1 = zeroed::<Workspace<f64, 1, 128, 512>>();
    let mut s = Solver::new(bar, &mut ws1).unwrap();
    g.bench_function("bar_1d_tsph", |b| b.iter(|| s.step().unwrap()));
    for (nx, ny) in [(21, 41), (81, 161), (201, 401), (401, 801)] {
        for (name, m) in [("tsph", Method::Tsph), ("tg", tg())] {
            if name == "tg" && nx > 201 {
                continue;
            }
            let mut ws = zeroed::<Workspace<f64, 2, N, E>>();
            let mut fem = zeroed::<FemWorkspace<f64, N, E>>();
            let mut s = Solver::with_fem(specimen(nx, ny, m), &mut ws, &mut fem).unwrap();
            g.bench_with_input(BenchmarkId::new(name, format!("{nx}x{ny}")), &(), |b, _| b.iter(|| s.step().unwrap()));
        }
    }
    g.finish();
}

fn setup(c: &mut Criterion) {
    let mut g = c.benchmark_group("setup");
    g.sample_size(10);
    for (nx, ny) in [(21, 41), (81, 161), (201, 401), (401, 801)] {
        let mut ws = zeroed::<Workspace<f64, 2, N, E>>();
        g.bench_with_input(BenchmarkId::new("tsph", format!("{nx}x{ny}")), &(), |b, _| {
            b.iter(|| {
                let s = Solver::new(specimen(nx, ny, Method::Tsph), &mut ws).unwrap();
                s.steps()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, steps, setup);
criterion_main!(benches);
