//! The executor of the loops over target particles: chunked runs, in any order, give the same
//! bits as the serial loop (each output is computed by the same code from the same inputs), and
//! report the error of the lowest particle.

use crate::common;

use common::{block, Reversed};
use tsph::{cases, Diagonal, FemWorkspace, Kernel, Mass, Material, Method, Model, Perzyna, Serial, Solver, Workspace};

fn material(residual: f64) -> Material<f64> {
    Material {
        density: 2000.0,
        young: 8e7,
        poisson: 0.3,
        model: Model::Perzyna(Perzyna { yield_stress: 5e5, hardening: -8e6, fluidity: 25.0, exponent: 1.0, residual_yield: residual }),
    }
}

fn bits(s: impl IntoIterator<Item = tsph::Fields<f64>>) -> Vec<u64> {
    s.into_iter().flat_map(|f| f.s.iter().chain(f.v.iter()).chain([f.evp].iter()).map(|x| x.to_bits()).collect::<Vec<_>>()).collect()
}

#[test]
fn chunked_runs_are_bit_identical() {
    for method in [
        Method::Tsph,
        Method::TaylorGalerkin { mass: Mass::Consistent { tolerance: 1e-10, max_iterations: 200 }, diagonal: Diagonal::Up },
    ] {
        let p = || {
            let mut p = cases::specimen(0.5, 1.0, 21, 41, material(1e5), 1.0, 8e-3, 2e-5, Kernel::default()).unwrap();
            p.method = method;
            p
        };
        let (mut wa, mut wb) = (Workspace::<f64, 2, 2048, 16384>::boxed(), Workspace::<f64, 2, 2048, 16384>::boxed());
        let (mut fa, mut fb) = (FemWorkspace::<f64, 2048, 16384>::boxed(), FemWorkspace::<f64, 2048, 16384>::boxed());
        let mut a = Solver::with_fem(p(), &mut wa, &mut fa).unwrap();
        let mut b = Solver::with_fem(p(), &mut wb, &mut fb).unwrap();
        for n in 0..500 {
            let ra = a.step_with(&Serial).unwrap();
            let rb = b.step_with(&Reversed(37)).unwrap();
            assert_eq!(ra.max_speed.to_bits(), rb.max_speed.to_bits(), "step {n}");
        }
        assert_eq!(bits(a.real()), bits(b.real()), "{method:?}");
        assert_eq!(bits(a.virtual_fields()), bits(b.virtual_fields()));
    }
}

/// The error is the lowest particle's, as in the serial loop: softening to zero without a
/// residual strength fails at the same particle and step either way.
#[test]
fn chunked_runs_report_the_same_error() {
    let run = |chunked: bool| {
        let p = cases::specimen(0.5, 1.0, 21, 41, material(0.0), 1.0, 8e-3, 4e-5, Kernel::default()).unwrap();
        let mut ws = Workspace::<f64, 2, 2048, 16384>::boxed();
        let mut s = Solver::new(p, &mut ws).unwrap();
        loop {
            let r = if chunked { s.step_with(&Reversed(16)) } else { s.step() };
            if let Err(e) = r {
                return (e, s.steps());
            }
        }
    };
    assert_eq!(run(false), run(true));
}

/// 3D: chunked runs in reverse order give the serial bits (Perzyna with the band's softening,
/// and the limited scheme), and the same error when the yield stress softens to zero.
#[test]
fn chunked_3d_runs_are_bit_identical() {
    for (m, limiter) in [(material(1e5), tsph::Limiter::None), (material(1e5), tsph::Limiter::MONOTONE)] {
        let p = || block([9, 17, 7], m, 2e-5, limiter);
        let (mut wa, mut wb) = (Workspace::<f64, 3, 2048, 32768>::boxed(), Workspace::<f64, 3, 2048, 32768>::boxed());
        let mut a = Solver::new(p(), &mut wa).unwrap();
        let mut b = Solver::new(p(), &mut wb).unwrap();
        for n in 0..300 {
            let ra = a.step_with(&Serial).unwrap();
            let rb = b.step_with(&Reversed(37)).unwrap();
            assert_eq!(ra.max_speed.to_bits(), rb.max_speed.to_bits(), "step {n}");
        }
        assert!(a.real().iter().any(|f| f.evp > 0.0), "the block yields");
        assert_eq!(bits(a.real()), bits(b.real()), "{limiter:?}");
        assert_eq!(bits(a.virtual_fields()), bits(b.virtual_fields()));
    }
    let run = |chunked: bool| {
        let p = block([9, 17, 7], material(0.0), 4e-5, tsph::Limiter::None);
        let mut ws = Workspace::<f64, 3, 2048, 32768>::boxed();
        let mut s = Solver::new(p, &mut ws).unwrap();
        for _ in 0..5000 {
            let r = if chunked { s.step_with(&Reversed(16)) } else { s.step() };
            if let Err(e) = r {
                return Some((e, s.steps()));
            }
        }
        None
    };
    let serial = run(false);
    assert_eq!(serial, run(true));
}
