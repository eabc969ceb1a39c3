//! The equivalent viscoplastic strain `evp` is non-negative and non-decreasing at every real
//! particle, step after step. Expected value: its definition, `evp(t) = int_0^t gamma <phi> dt`
//! with `gamma <phi> >= 0` (eq. 4-6), so `evp >= 0` and `evp(t + dt) >= evp(t)` exactly.
//! Checked on the paper's two viscoplastic problems as shipped (`host/cases/specimen_2d.toml`,
//! `host/cases/bar_perzyna_n0.toml` and `bar_perzyna_n2.toml`), with each spatial method.

use tsph::{
    cases, Diagonal, FemWorkspace, Kernel, Limiter, Mass, Material, Method, Model, Perzyna, Problem, Real,
    Solver, Workspace,
};

/// Runs `steps` steps and checks every real particle's `evp` after each one; returns the largest
/// `evp` reached (so a test can also say that the material did yield).
fn check_monotone<T: Real + core::fmt::Debug, const D: usize, const N: usize, const E: usize>(
    p: Problem<T, D>,
    steps: usize,
    what: &str,
) -> T {
    let mut ws = Workspace::<T, D, N, E>::boxed();
    let mut fem = FemWorkspace::<T, N, E>::boxed();
    let consistent = matches!(p.method, Method::TaylorGalerkin { mass: Mass::Consistent { .. }, .. });
    let mut s = if consistent { Solver::with_fem(p, &mut ws, &mut fem) } else { Solver::new(p, &mut ws) }.unwrap();
    let mut prev: Vec<T> = s.real().iter().map(|f| f.evp).collect();
    assert!(prev.iter().all(|&e| e == T::ZERO), "{what}: evp starts at zero");
    let mut top = T::ZERO;
    for n in 1..=steps {
        s.step().unwrap();
        for (i, (f, old)) in s.real().iter().zip(prev.iter_mut()).enumerate() {
            assert!(f.evp >= T::ZERO, "{what}: evp = {:?} < 0 at particle {i} after step {n}", f.evp);
            assert!(f.evp >= *old, "{what}: evp fell from {:?} to {:?} at particle {i} in step {n}", *old, f.evp);
            *old = f.evp;
            top = top.r_max(f.evp);
        }
    }
    top
}

fn specimen_material<T: Real>() -> Material<T> {
    Material {
        density: T::of(2000.0),
        young: T::of(8e7),
        poisson: T::of(0.3),
        model: Model::Perzyna(Perzyna {
            yield_stress: T::of(5e5),
            hardening: T::of(-8e6),
            fluidity: T::of(25.0),
            exponent: T::of(1.0),
            residual_yield: T::of(1e5),
        }),
    }
}

/// `host/cases/specimen_2d.toml`: 21 x 41 real particles, dt = 4e-5 s, 250 steps (10 ms).
fn specimen<T: Real>() -> Problem<T, 2> {
    let k = Kernel { h_over_dx: T::of(0.6), ..Kernel::default() };
    cases::specimen(T::of(0.5), T::ONE, 21, 41, specimen_material(), T::ONE, T::of(8e-3), T::of(4e-5), k).unwrap()
}

/// `host/cases/bar_perzyna_n0.toml` (N = 0, gamma = 1) and `bar_perzyna_n2.toml` (N = 2): 100
/// particles, dt = 5e-5 s, 240 steps (12 ms).
fn bar<T: Real>(exponent: f64, fluidity: f64) -> Problem<T, 1> {
    let m = Material {
        density: T::of(2000.0),
        young: T::of(8e7),
        poisson: T::ZERO,
        model: Model::Perzyna(Perzyna {
            yield_stress: T::of(4e5),
            hardening: T::of(-8e6),
            fluidity: T::of(fluidity),
            exponent: T::of(exponent),
            residual_yield: T::ZERO,
        }),
    };
    cases::bar(T::ONE, 100, m, T::ONE, T::of(2.5e-3), T::of(5e-5), Kernel::default()).unwrap()
}

fn methods() -> [Method; 3] {
    [
        Method::Tsph,
        Method::TaylorGalerkin { mass: Mass::Lumped, diagonal: Diagonal::Up },
        Method::TaylorGalerkin { mass: Mass::Consistent { tolerance: 1e-10, max_iterations: 200 }, diagonal: Diagonal::Up },
    ]
}

#[test]
fn specimen_evp_never_decreases() {
    for method in methods() {
        for limiter in [Limiter::None, Limiter::Monotone] {
            if limiter != Limiter::None && method != Method::Tsph {
                continue; // the limiter is for TSPH only in 2D (Problem::validate)
            }
            let what = format!("specimen {method:?} {limiter:?} f64");
            let mut p = specimen::<f64>();
            p.method = method;
            p.limiter = limiter;
            let top = check_monotone::<f64, 2, 2048, 16384>(p, 250, &what);
            assert!(top > 0.05, "{what}: the specimen yields (largest evp {top})");
        }
    }
    let mut p = specimen::<f32>();
    p.method = Method::Tsph;
    assert!(check_monotone::<f32, 2, 2048, 16384>(p, 250, "specimen f32") > 0.05);
}

#[test]
fn perzyna_bars_evp_never_decrease() {
    for (exponent, fluidity) in [(0.0, 1.0), (2.0, 2.0)] {
        for method in methods() {
            for limiter in [Limiter::None, Limiter::Monotone] {
                if limiter != Limiter::None && matches!(method, Method::TaylorGalerkin { mass: Mass::Consistent { .. }, .. }) {
                    continue; // not with the consistent mass (Problem::validate)
                }
                let what = format!("bar N = {exponent} {method:?} {limiter:?}");
                let mut p = bar::<f64>(exponent, fluidity);
                p.method = method;
                p.limiter = limiter;
                let mut steps = 240;
                if let Method::TaylorGalerkin { mass: Mass::Consistent { .. }, .. } = method {
                    // Stable up to Courant 1/sqrt(3) only: half the time step, twice the steps.
                    p.dt = 2.5e-5;
                    steps = 480;
                }
                let top = check_monotone::<f64, 1, 512, 2048>(p, steps, &what);
                assert!(top > 1e-3, "{what}: the bar yields (largest evp {top})");
            }
        }
        let p = bar::<f32>(exponent, fluidity);
        assert!(check_monotone::<f32, 1, 512, 2048>(p, 240, "bar f32") > 1e-3);
    }
}
