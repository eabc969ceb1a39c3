//! Taylor-Galerkin FEM on the same two-step Taylor structure: exact identities with TSPH.

use tsph::{Diagonal, FemWorkspace, Kernel, Mass, Material, Method, Model, Solver, Workspace};

const N: usize = 2048;
const E: usize = 16384;

fn elastic(poisson: f64) -> Material<f64> {
    Material { density: 2000.0, young: 8e7, poisson, model: Model::Elastic }
}

fn tg(mass: Mass) -> Method {
    Method::TaylorGalerkin { mass, diagonal: Diagonal::Up }
}

/// With a lumped mass, 1D linear elements and one Gauss point per element, Taylor-Galerkin is the
/// two-step Lax-Wendroff scheme, and so is TSPH with nearest-neighbour support (module docs of
/// `fem`); at the bar's ends both use the one-sided half-cell difference with the prescribed
/// velocity. Expected: the same stress and velocity at every particle and step, to round-off
/// (the sums run in another order).
#[test]
fn lumped_tg_is_tsph_on_the_elastic_bar() {
    let p = tsph::cases::bar(1.0, 100, elastic(0.0), 1.0, 2.5e-3, 5e-5, Kernel::default()).unwrap();
    let mut q = p.clone();
    q.method = tg(Mass::Lumped);
    let mut wa = Workspace::<f64, 1, N, E>::boxed();
    let mut wb = Workspace::<f64, 1, N, E>::boxed();
    let mut a = Solver::new(p, &mut wa).unwrap();
    let mut b = Solver::new(q, &mut wb).unwrap();
    for n in 0..240 {
        a.step().unwrap();
        b.step().unwrap();
        for (i, (x, y)) in a.real().iter().zip(b.real()).enumerate() {
            assert!((x.s[0] - y.s[0]).abs() < 1e-9 * 8e5, "step {n} particle {i}: {} {}", x.s[0], y.s[0]);
            assert!((x.v[0] - y.v[0]).abs() < 1e-9, "step {n} particle {i}");
        }
    }
}

/// In 2D the lumped T3 scheme differs from TSPH (triangles, not cells), but it conserves what the
/// divergence theorem says it must: at interior nodes the own weight of the gradient operator is
/// zero. Here the run-level check: the elastic specimen's energy does not grow after the pulse.
#[test]
fn tg_specimen_energy_does_not_grow() {
    for mass in [Mass::Lumped, Mass::Consistent { tolerance: 1e-10, max_iterations: 200 }] {
        let mut p = tsph::cases::specimen(0.5, 1.0, 21, 41, elastic(0.3), 1.0, 8e-3, 2e-5, Kernel::default()).unwrap();
        p.method = tg(mass);
        let mut ws = Workspace::<f64, 2, N, E>::boxed();
        let mut fem = FemWorkspace::<f64, N, E>::boxed();
        let mut s = Solver::with_fem(p, &mut ws, &mut fem).unwrap();
        for _ in 0..400 {
            s.step().unwrap();
        }
        let e8 = s.energy().total();
        for n in 400..1000 {
            s.step().unwrap();
            let e = s.energy().total();
            assert!(e <= e8 * 1.001, "{mass:?} step {n}: {e} above {e8}");
        }
    }
}

/// A consistent mass without its storage is an error, not a silent lumped run.
#[test]
fn consistent_mass_needs_its_workspace() {
    let mut p = tsph::cases::bar(1.0, 100, elastic(0.0), 1.0, 2.5e-3, 1e-5, Kernel::default()).unwrap();
    p.method = tg(Mass::Consistent { tolerance: 1e-10, max_iterations: 100 });
    let mut ws = Workspace::<f64, 1, N, E>::boxed();
    assert!(matches!(Solver::new(p, &mut ws).err(), Some(tsph::Error::Invalid { .. })));
}
