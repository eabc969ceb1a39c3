//! Several materials in the core: the per-particle path computes exactly what the one-material
//! path does when every particle's material is the same, and bad indices are refused.

use crate::common;

use common::bits;
use tsph::{cases, Kernel, Limiter, Material, Model, Perzyna, Set, Solver, Workspace};

fn perzyna() -> Material<f64> {
    // The paper's viscoplastic bar (section 4.1.2): yields under the 1 m/s push.
    Material {
        density: 2000.0,
        young: 8e7,
        poisson: 0.0,
        model: Model::Perzyna(Perzyna { yield_stress: 4e5, hardening: -8e6, fluidity: 1.0, exponent: 0.0, residual_yield: 0.0 }),
    }
}

/// Expected: bit-identical histories. The same material as material 0 and as material 1, every
/// particle given index 1: the step takes the per-particle path (lane groups, limiter with its
/// per-material constants, Perzyna sources, energy) and must do the same operations.
#[test]
fn one_material_through_the_table_is_the_same_bits() {
    for limiter in [Limiter::None, Limiter::MONOTONE, Limiter::Smooth] {
        let mut p = cases::bar(1.0, 100, perzyna(), 1.0, 2.5e-3, 5e-5, Kernel::default()).unwrap();
        p.limiter = limiter;
        let mut q = p.clone();
        assert_eq!(q.materials.push(perzyna()).unwrap(), 1);
        let (mut wa, mut wb) = (Workspace::<f64, 1, 100, 256>::new(), Workspace::<f64, 1, 100, 256>::new());
        let mut a = Solver::new(p, &mut wa).unwrap();
        let mut b = Solver::new(q, &mut wb).unwrap();
        b.assign_materials(|_, _| 1).unwrap();
        assert_eq!(b.material_index(Set::Virtual, 7), 1);
        for _ in 0..120 {
            a.step().unwrap();
            b.step().unwrap();
        }
        assert_eq!(bits(&a), bits(&b), "{limiter:?}");
        assert_eq!(a.energy(), b.energy());
    }
}

/// The same in 2D (the paper's specimen lattice, smaller), elastic: with the paper's scheme and
/// alternate rows of material 0 and 1 (lane groups broken at every change), and with the
/// default limiter and every particle of material 1. (With the limiter, rows of two indices
/// differ in the last bits even for equal constants: a neighbour of another index has its
/// characteristic differences re-expressed with `Z * (1 / Z)`, not exactly 1.)
#[test]
fn one_material_through_the_table_is_the_same_bits_2d() {
    let m = Material { density: 2000.0, young: 8e7, poisson: 0.3, model: Model::Elastic };
    for (limiter, rows) in [(Limiter::None, true), (Limiter::MONOTONE, false)] {
        let mut p = cases::specimen(0.5, 1.0, 11, 21, m, 1.0, 8e-3, 4e-5, Kernel::default()).unwrap();
        p.limiter = limiter;
        let mut q = p.clone();
        q.materials.push(m).unwrap();
        let mut wa = Box::new(Workspace::<f64, 2, 231, 2048>::new());
        let mut wb = Box::new(Workspace::<f64, 2, 231, 2048>::new());
        let mut a = Solver::new(p, &mut wa).unwrap();
        let mut b = Solver::new(q, &mut wb).unwrap();
        b.assign_materials(|_, i| if rows { (i / 11 % 2) as u8 } else { 1 }).unwrap();
        for _ in 0..60 {
            a.step().unwrap();
            b.step().unwrap();
        }
        assert_eq!(bits(&a), bits(&b), "{limiter:?}");
    }
}

/// An index beyond the table is refused and leaves every particle of material 0.
#[test]
fn an_index_beyond_the_table_is_refused() {
    let p = cases::bar(1.0, 100, perzyna(), 1.0, 2.5e-3, 5e-5, Kernel::default()).unwrap();
    let mut w = Workspace::<f64, 1, 100, 256>::new();
    let mut s = Solver::new(p, &mut w).unwrap();
    let e = s.assign_materials(|_, i| u8::from(i == 5)).unwrap_err();
    assert_eq!(e, tsph::Error::OutOfRange { name: "material index", requirement: "below the problem's number of materials" });
    assert_eq!(s.material_index(Set::Real, 5), 0);
}
