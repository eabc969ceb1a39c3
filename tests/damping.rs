//! Mass-proportional damping ([`Boundary::damping`]): the exact decay of a rigid motion, the
//! prescribed velocities kept, no change without it, bad rates refused.

use crate::common;

use common::{big_stack, bits, tsph_problem};
use tsph::{Boundary, Face, Fields, Lattice, Limiter, Material, Model, Set, Solver, TimeFunction, Workspace};

fn material() -> Material<f64> {
    Material { density: 2000.0, young: 8e7, poisson: 0.3, model: Model::Elastic }
}

/// Expected (exact solution of `dv/dt = -alpha v` for a rigid translation, whose strain rate the
/// corrected gradient makes zero to round-off): a free plate moving at `v0` everywhere has, after
/// `n` steps, the velocity `v0 exp(-alpha dt)^n` at every particle, and no stress beyond
/// round-off; with both schemes. Tolerance 1e-9 relative: the corrected gradient of a uniform
/// field is zero only to round-off (the difference form's own value is an interpolation), so a
/// stress of order `E 1e-16` per step arises (bound: `1e-12 E`; measured 1.1e-6 Pa, `1.4e-14 E`) and feeds back into the velocity (measured: 1.6e-11
/// after 100 steps).
#[test]
fn a_rigid_motion_decays_exactly() {
    big_stack(|| {
        let lat = Lattice::<f64, 2>::new([11, 21], [0.5, 1.0]).unwrap();
        let (alpha, dt) = (50.0, 1e-4);
        let mut b = Boundary::new();
        b.damping(alpha).unwrap();
        for limiter in [Limiter::None, Limiter::MONOTONE] {
            let p = tsph_problem(lat, material(), b.clone(), dt, limiter);
            let mut ws = Workspace::<f64, 2, 231, 8192>::boxed();
            let mut s = Solver::new(p, &mut ws).unwrap();
            let n = lat.len(Set::Real);
            let mut f = Fields::ZERO;
            f.v = [0.3, -0.2, 0.0];
            s.restore(0, &vec![f; n], &vec![[0.0; 2]; n]).unwrap();
            for _ in 0..100 {
                s.step().unwrap();
            }
            let k = libm::pow(libm::exp(-alpha * dt), 100.0);
            for (i, g) in s.real().iter().enumerate() {
                for c in 0..2 {
                    let want = f.v[c] * k;
                    assert!(((g.v[c] - want) / want).abs() < 1e-9, "{limiter:?} particle {i}: {} vs {want}", g.v[c]);
                }
                assert!(g.s.iter().all(|x| x.abs() < 1e-12 * 8e7), "{limiter:?} particle {i}: {:?}", g.s);
            }
        }
    });
}

/// Expected (the condition's definition): a prescribed velocity on a face stays exactly its value
/// under damping, and a damping rate of zero computes the same bits as a problem without one.
#[test]
fn prescribed_velocities_stay_and_zero_is_no_damping() {
    big_stack(|| {
        let lat = Lattice::<f64, 2>::new([11, 21], [0.5, 1.0]).unwrap();
        let mut b = Boundary::new();
        b.velocity(Face::high(1), 1, TimeFunction::Constant(-1.0)).unwrap();
        b.velocity(Face::low(1), 1, TimeFunction::Constant(0.0)).unwrap();
        let run = |b: &Boundary<f64>| {
            let p = tsph_problem(lat, material(), b.clone(), 4e-5 * 2.0, Limiter::MONOTONE);
            let mut ws = Workspace::<f64, 2, 231, 8192>::boxed();
            let mut s = Solver::new(p, &mut ws).unwrap();
            for _ in 0..50 {
                s.step().unwrap();
            }
            let top: Vec<f64> = (0..lat.len(Set::Real)).filter(|&i| lat.on_face(i, Face::high(1))).map(|i| s.real().get(i).unwrap().v[1]).collect();
            (bits(&s), top, s.energy().kinetic)
        };
        let (plain, _, k0) = run(&b);
        let mut z = b.clone();
        z.damping(0.0).unwrap();
        assert_eq!(plain, run(&z).0);
        let mut d = b.clone();
        d.damping(200.0).unwrap();
        let (_, top, k) = run(&d);
        assert!(top.iter().all(|&v| v == -1.0), "{top:?}");
        assert!(k < k0, "damping removes kinetic energy: {k} vs {k0}");
    });
}

/// Expected: a rate that is negative or not finite is refused, naming `damping`.
#[test]
fn bad_rates_are_refused() {
    for r in [-1.0, f64::NAN, f64::INFINITY] {
        let e = Boundary::<f64>::new().damping(r).map(|_| ()).unwrap_err();
        assert!(format!("{e}").contains("damping"), "{e}");
    }
}
