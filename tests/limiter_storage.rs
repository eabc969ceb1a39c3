//! The limiter's storage (`Workspace`'s fifth parameter `L`): a workspace with `L = 0` runs the
//! paper's scheme with the same bits as the default one (the paper's scheme never reads the
//! limiter's storage), a limited problem that does not fit `L` is a capacity error (not a
//! panic), and `Solver::used_bytes` is the size of the workspace sized exactly for the run.

use crate::common;

use common::{big_stack, bits};
use tsph::{cases, Error, Kernel, Limiter, Material, Model, Problem, Solver, Workspace};

fn elastic(poisson: f64) -> Material<f64> {
    Material { density: 2000.0, young: 8e7, poisson, model: Model::Elastic }
}

/// The paper's bar (section 4.1) on 251 particles: 250 virtual particles; its requirements are
/// `N = 251`, `E = 6` (asserted in the `sizing` module's doc test).
fn bar(limiter: Limiter) -> Problem<f64, 1> {
    let mut p = cases::bar(1.0, 251, elastic(0.0), 1.0, 2.5e-3, 1.5e-5, Kernel::default()).unwrap();
    p.limiter = limiter;
    p
}
const BAR_N: usize = 251;
const BAR_E: usize = 6;
const BAR_VIRT: usize = 250;

/// The paper's specimen (section 4.2) on a 21 x 41 lattice: 861 real and 800 virtual particles.
fn specimen(limiter: Limiter) -> Problem<f64, 2> {
    let mut p = cases::specimen(0.5, 1.0, 21, 41, elastic(0.3), 1.0, 8e-3, 4e-5, Kernel::default()).unwrap();
    p.limiter = limiter;
    p
}
const SPEC_N: usize = 861;
const SPEC_E: usize = 664;
/// With a limiter the specimen's symmetry planes mirror the rows at its symmetric face
/// (`SymmetryPlanes::Auto`), which gives fewer row classes.
const SPEC_E_LIMITED: usize = 510;
const SPEC_VIRT: usize = 800;

/// Runs `steps` steps and returns the bits of every unknown after each of them.
fn history<const D: usize, const N: usize, const E: usize, const L: usize>(mut s: Solver<'_, f64, D, N, E, L>, steps: usize) -> Vec<u64> {
    let mut h = bits(&s);
    for _ in 0..steps {
        s.step().unwrap();
        h.extend(bits(&s));
    }
    h
}

/// Expected: the same bits in a workspace without limiter storage (`L = 0`, sized exactly) as in
/// a default one with room to spare (`L = N`): the paper's scheme never reads `chars` or
/// `edges`, so their absence cannot change a result. The runs go through the lane groups and
/// the boundary rows (the bar's wave reflects at the wall; the specimen's top is pressed).
#[test]
fn paper_scheme_without_limiter_storage_gives_the_same_bits() {
    big_stack(|| {
        let mut big = Workspace::<f64, 1, 300, 64>::boxed();
        let mut exact = Workspace::<f64, 1, BAR_N, BAR_E, 0>::boxed();
        let a = history(Solver::new(bar(Limiter::None), &mut big).unwrap(), 300);
        let b = history(Solver::new(bar(Limiter::None), &mut exact).unwrap(), 300);
        assert_eq!(a.len(), b.len());
        assert!(a == b, "1D bar: L = 0 differs from the default workspace");
        // The wave has moved (the comparison is not one of two zero states).
        assert!(a.iter().rev().take(2 * BAR_N).any(|&x| x != 0));

        let mut big = Workspace::<f64, 2, 1024, 1024>::boxed();
        let mut exact = Workspace::<f64, 2, SPEC_N, SPEC_E, 0>::boxed();
        let a = history(Solver::new(specimen(Limiter::None), &mut big).unwrap(), 120);
        let b = history(Solver::new(specimen(Limiter::None), &mut exact).unwrap(), 120);
        assert_eq!(a.len(), b.len());
        assert!(a == b, "2D specimen: L = 0 differs from the default workspace");
        assert!(a.iter().rev().take(SPEC_N).any(|&x| x != 0));
    });
}

/// Expected: a limited problem in a workspace whose `L` is below its virtual particle count is
/// the capacity error naming the limiter's particles, the number needed (the virtual
/// particles: 250 on the 251-particle bar, 20 x 40 on the specimen) and `L`; with `L` equal to
/// the virtual particle count it runs, with the same bits as in the default workspace (the
/// limiter reads the storage of the virtual particles only). Every limiter other than `None`
/// needs the storage: the recommended one and the most dissipative.
#[test]
fn limited_problem_needs_limiter_storage_for_every_virtual_particle() {
    big_stack(|| {
        for m in [Limiter::MONOTONE, Limiter::Minmod] {
            let mut none = Workspace::<f64, 1, BAR_N, BAR_E, 0>::boxed();
            let e = Solver::new(bar(m), &mut none).unwrap_err();
            assert_eq!(e, Error::Capacity { what: "limiter particles", needed: BAR_VIRT, capacity: 0 });
            let mut short = Workspace::<f64, 1, BAR_N, BAR_E, { BAR_VIRT - 1 }>::boxed();
            let e = Solver::new(bar(m), &mut short).unwrap_err();
            assert_eq!(e, Error::Capacity { what: "limiter particles", needed: BAR_VIRT, capacity: BAR_VIRT - 1 });
            let mut none = Workspace::<f64, 2, SPEC_N, SPEC_E, 0>::boxed();
            let e = Solver::new(specimen(m), &mut none).unwrap_err();
            assert_eq!(e, Error::Capacity { what: "limiter particles", needed: SPEC_VIRT, capacity: 0 });

            let mut big = Workspace::<f64, 1, 300, 64>::boxed();
            let mut exact = Workspace::<f64, 1, BAR_N, BAR_E, BAR_VIRT>::boxed();
            let a = history(Solver::new(bar(m), &mut big).unwrap(), 300);
            let b = history(Solver::new(bar(m), &mut exact).unwrap(), 300);
            assert!(a == b, "1D bar, {m:?}: L = 250 differs from the default workspace");
            let mut big = Workspace::<f64, 2, 1024, 1024>::boxed();
            let mut exact = Workspace::<f64, 2, SPEC_N, SPEC_E_LIMITED, SPEC_VIRT>::boxed();
            let a = history(Solver::new(specimen(m), &mut big).unwrap(), 60);
            let b = history(Solver::new(specimen(m), &mut exact).unwrap(), 60);
            assert!(a == b, "2D specimen, {m:?}: L = 800 differs from the default workspace");
        }
    });
}

/// Expected: `used_bytes` is the compiler's size of the workspace sized exactly for the run,
/// `L = 0` for the paper's scheme and `L` = the virtual particles with the limiter, whatever
/// workspace the run is in; `Requirements` gives the same capacities and bytes.
#[test]
fn used_bytes_is_the_size_of_the_exact_workspace() {
    use core::mem::size_of;
    big_stack(|| {
        let mut big = Workspace::<f64, 1, 300, 64>::boxed();
        let mut exact = Workspace::<f64, 1, BAR_N, BAR_E, 0>::boxed();
        let want = size_of::<Workspace<f64, 1, BAR_N, BAR_E, 0>>();
        assert_eq!(Solver::new(bar(Limiter::None), &mut big).unwrap().used_bytes(), want);
        assert_eq!(Solver::new(bar(Limiter::None), &mut exact).unwrap().used_bytes(), want);
        let need = bar(Limiter::None).requirements().unwrap();
        assert_eq!((need.particles, need.entries, need.limiter_particles), (BAR_N, BAR_E, 0));
        assert_eq!(need.workspace_bytes::<f64, 1>(), want);
        assert!(need.fits_with::<BAR_N, BAR_E, 0>());

        let mut exact = Workspace::<f64, 1, BAR_N, BAR_E, BAR_VIRT>::boxed();
        let want = size_of::<Workspace<f64, 1, BAR_N, BAR_E, BAR_VIRT>>();
        assert_eq!(Solver::new(bar(Limiter::MONOTONE), &mut big).unwrap().used_bytes(), want);
        assert_eq!(Solver::new(bar(Limiter::MONOTONE), &mut exact).unwrap().used_bytes(), want);
        let need = bar(Limiter::MONOTONE).requirements().unwrap();
        assert_eq!(need.limiter_particles, BAR_VIRT);
        assert_eq!(need.workspace_bytes::<f64, 1>(), want);
        assert!(need.fits_with::<BAR_N, BAR_E, BAR_VIRT>() && !need.fits_with::<BAR_N, BAR_E, { BAR_VIRT - 1 }>());

        let mut big = Workspace::<f64, 2, 1024, 1024>::boxed();
        let want = size_of::<Workspace<f64, 2, SPEC_N, SPEC_E, 0>>();
        assert_eq!(Solver::new(specimen(Limiter::None), &mut big).unwrap().used_bytes(), want);
        assert_eq!(specimen(Limiter::None).requirements().unwrap().workspace_bytes::<f64, 2>(), want);
        let need = specimen(Limiter::MONOTONE).requirements().unwrap();
        assert_eq!((need.particles, need.entries, need.limiter_particles), (SPEC_N, SPEC_E_LIMITED, SPEC_VIRT));
        let want = size_of::<Workspace<f64, 2, SPEC_N, SPEC_E_LIMITED, SPEC_VIRT>>();
        assert_eq!(Solver::new(specimen(Limiter::MONOTONE), &mut big).unwrap().used_bytes(), want);
        assert_eq!(specimen(Limiter::MONOTONE).requirements().unwrap().workspace_bytes::<f64, 2>(), want);
        // The limiter's storage: 2 D D 8 + 1 = 65 bytes per virtual particle (800 here), up to
        // the word rounding.
        let saved = size_of::<Workspace<f64, 2, SPEC_N, SPEC_E, SPEC_VIRT>>() - size_of::<Workspace<f64, 2, SPEC_N, SPEC_E, 0>>();
        assert!((SPEC_VIRT * 65..SPEC_VIRT * 65 + 8).contains(&saved), "{saved}");
    });
}
