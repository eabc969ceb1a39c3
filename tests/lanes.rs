//! The lane groups (several targets per vector operation, `tsph::lanes`) compute the scalar
//! path's bits: the same runs with the groups switched off give identical states, speeds and
//! errors. The expected values come from the scalar path itself: the property tested is that
//! grouping targets changes nothing, on runs that actually use the groups (checked).

use crate::common;

use common::{big_stack, bits, block};
use tsph::{cases, Diagonal, FemWorkspace, Gradient, Interpolation, Kernel, Mass, Material, Method, Model, Perzyna, Problem, Solver, Workspace};

const N: usize = 2048;
const E: usize = 65536;

fn material(residual: f64, exponent: f64) -> Material<f64> {
    Material {
        density: 2000.0,
        young: 8e7,
        poisson: 0.3,
        model: Model::Perzyna(Perzyna { yield_stress: 5e5, hardening: -8e6, fluidity: 25.0, exponent, residual_yield: residual }),
    }
}

/// Runs `steps` steps with and without lane groups; returns the share of grouped targets.
fn same_bits<const D: usize>(problem: impl Fn() -> Problem<f64, D>, steps: usize) -> f64 {
    let (mut wa, mut wb) = (Workspace::<f64, D, N, E>::boxed(), Workspace::<f64, D, N, E>::boxed());
    let (mut fa, mut fb) = (FemWorkspace::<f64, N, E>::boxed(), FemWorkspace::<f64, N, E>::boxed());
    let mut a = Solver::with_fem(problem(), &mut wa, &mut fa).unwrap();
    let mut b = Solver::with_fem(problem(), &mut wb, &mut fb).unwrap();
    let [l1, l2] = a.lane_targets();
    let share = (l1 + l2) as f64 / (a.real().len() + a.virtual_fields().len()) as f64;
    b.set_lane_groups(false);
    assert_eq!(b.lane_targets(), [0, 0]);
    for n in 0..steps {
        let (ra, rb) = (a.step(), b.step());
        match (ra, rb) {
            (Ok(ra), Ok(rb)) => assert_eq!(ra.max_speed.to_bits(), rb.max_speed.to_bits(), "step {n}"),
            (ra, rb) => {
                assert_eq!(ra.map(|r| r.time), rb.map(|r| r.time), "step {n}: the same error");
                break;
            }
        }
    }
    assert_eq!(bits(&a), bits(&b));
    share
}

#[test]
fn specimen_with_a_shear_band() {
    big_stack(specimen_with_a_shear_band_on_a_big_stack);
}

fn specimen_with_a_shear_band_on_a_big_stack() {
    // Softening Perzyna with a residual strength: the band forms (plastic sources in the groups).
    let share = same_bits(|| cases::specimen(0.5, 1.0, 21, 41, material(1e5, 1.0), 1.0, 10e-3, 2e-5, Kernel::default()).unwrap(), 500);
    assert!(share > 0.5, "lane groups used for {share} of the targets");
    // N = 2 and another lattice (odd number of cells across, groups cut at row ends).
    let share = same_bits(|| cases::specimen(0.4, 1.0, 18, 37, material(1e5, 2.0), 1.0, 10e-3, 2e-5, Kernel::default()).unwrap(), 300);
    assert!(share > 0.5, "{share}");
}

#[test]
fn specimen_failing_the_same_way() {
    big_stack(specimen_failing_the_same_way_on_a_big_stack);
}

fn specimen_failing_the_same_way_on_a_big_stack() {
    // No residual strength: the yield stress softens to zero; both paths fail at the same step
    // with the same error (the lowest particle's).
    let p = || cases::specimen(0.5, 1.0, 21, 41, material(0.0, 1.0), 1.0, 10e-3, 4e-5, Kernel::default()).unwrap();
    same_bits(p, 400);
    let mut wa = Workspace::<f64, 2, N, E>::boxed();
    let mut wb = Workspace::<f64, 2, N, E>::boxed();
    let mut a = Solver::new(p(), &mut wa).unwrap();
    let mut b = Solver::new(p(), &mut wb).unwrap();
    b.set_lane_groups(false);
    let ea = (0..400).find_map(|_| a.step().err()).expect("softening to zero fails");
    let eb = (0..400).find_map(|_| b.step().err()).expect("softening to zero fails");
    assert_eq!(ea, eb);
}

#[test]
fn bar_and_taylor_galerkin() {
    big_stack(bar_and_taylor_galerkin_on_a_big_stack);
}

fn bar_and_taylor_galerkin_on_a_big_stack() {
    let bar = |m: Material<f64>| move || cases::bar(1.0, 100, m, 1.0, 4e-3, 5e-5, Kernel::default()).unwrap();
    let elastic = Material { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic };
    assert!(same_bits(bar(elastic), 240) > 0.5);
    assert!(same_bits(bar(material(1e5, 0.0)), 240) > 0.5);
    for mass in [Mass::Lumped, Mass::Consistent { tolerance: 1e-10, max_iterations: 200 }] {
        let tg = || {
            let mut p = cases::specimen(0.5, 1.0, 21, 41, material(1e5, 1.0), 1.0, 10e-3, 1e-5, Kernel::default()).unwrap();
            p.method = Method::TaylorGalerkin { mass, diagonal: Diagonal::Up };
            p
        };
        same_bits(tg, 200);
    }
}

/// Other kernel settings: wider supports (more neighbours per row, more rows grown at the
/// boundary), the printed Shepard interpolation and the printed gradient.
#[test]
fn other_kernels() {
    big_stack(other_kernels_on_a_big_stack);
}

fn other_kernels_on_a_big_stack() {
    for kernel in [
        Kernel { h_over_dx: 1.3, ..Kernel::default() },
        Kernel { h_over_dx: 0.9, interpolation: Interpolation::Shepard, gradient: Gradient::Printed, ..Kernel::default() },
    ] {
        let share = same_bits(|| cases::specimen(0.5, 1.0, 21, 41, material(1e5, 1.0), 1.0, 10e-3, 1e-5, kernel).unwrap(), 300);
        assert!(share > 0.3, "{kernel:?}: {share}");
    }
}

/// 3D (six stress components, 3D Perzyna, every kind of face, edge and corner): the groups
/// compute the scalar path's bits, with the scheme as printed and with the limiter.
#[test]
fn block_3d() {
    big_stack(block_3d_on_a_big_stack);
}

fn block_3d_on_a_big_stack() {
    let share = same_bits(|| block([9, 17, 7], material(1e5, 1.0), 2e-5, tsph::Limiter::None), 300);
    assert!(share > 0.3, "lane groups used for {share} of the targets");
    let elastic = Material { density: 2000.0, young: 8e7, poisson: 0.3, model: Model::Elastic };
    let share = same_bits(|| block([8, 15, 6], elastic, 4e-5, tsph::Limiter::MONOTONE), 200);
    assert!(share > 0.3, "{share}");
}

/// The components a dimension does not use stay zero, which the lane groups rely on: `restore`
/// refuses a state with anything else there, and stores a `-0.0` there as `+0.0`.
#[test]
fn restore_keeps_unused_components_zero() {
    big_stack(|| {
        let p = || cases::specimen(0.5, 1.0, 21, 41, material(1e5, 1.0), 1.0, 10e-3, 2e-5, Kernel::default()).unwrap();
        let mut w = Workspace::<f64, 2, N, E>::boxed();
        let mut s = Solver::new(p(), &mut w).unwrap();
        for _ in 0..10 {
            s.step().unwrap();
        }
        let (real, disp) = (s.real().iter().collect::<Vec<_>>(), s.displacement().to_vec());
        let mut bad = real.clone();
        bad[100].s[5] = 1.0; // zx stress in a plane-strain run
        assert!(s.restore(10, &bad, &disp).is_err());
        let mut bad = real.clone();
        bad[7].v[2] = 1e-300; // out-of-plane velocity
        assert!(s.restore(10, &bad, &disp).is_err());
        // A -0.0 in a component 2D does not use is a zero: accepted (the workspace does not
        // store that component; the 1D case, where it does, is in tests/solver.rs).
        let mut signed = real.clone();
        signed[3].s[4] = -0.0;
        s.restore(10, &signed, &disp).unwrap();
        assert_eq!(s.real().iter().collect::<Vec<_>>(), real);
    });
}
