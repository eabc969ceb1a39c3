//! Hostile input to the core (issue 16, items 9, 10, 12): no unbounded loop, no panic in debug or
//! release (these tests run with overflow checks in a debug `cargo test`), an error instead.

use tsph::operator::{GROWTH_ATTEMPTS, GROWTH_STEP, MAX_GROWTH};
use tsph::{
    Boundary, Diagonal, Error, Field, Kernel, Lattice, Mass, Material, Method, Model, Newmark, NewmarkBar,
    NewmarkWorkspace, Probe, Problem, Set, Solver, TimeFunction, Workspace,
};

const N: usize = 64;
const E: usize = 1024;

fn elastic() -> Material<f64> {
    Material {
        density: 2000.0,
        young: 8e7,
        poisson: 0.0,
        model: Model::Elastic,
    }
}

/// Item 9: the iteration cap tries exactly the supports the float bound allows: `h0 * 1.25^k`
/// while it is at most `MAX_GROWTH h0` (1.25^6 = 3.81 <= 4 < 1.25^7 = 4.77), so that capping by
/// count changes no result.
#[test]
fn item_9_growth_cap_matches_the_float_bound() {
    let mut h = 1.0_f64;
    let mut tried = 0;
    while h <= MAX_GROWTH * (1.0 + 1e-9) {
        tried += 1;
        h *= GROWTH_STEP;
    }
    assert_eq!(tried, GROWTH_ATTEMPTS);
}

/// Item 9: a probe between particles with `h0 = 0` or a denormal `h0` (which `h * 1.25` rounds
/// back to itself) returns an error instead of looping forever.
#[test]
fn item_9_probe_with_zero_or_denormal_h0_returns() {
    let lat = Lattice::<f64, 1>::new([5], [1.0]).unwrap();
    for h0 in [0.0, 5e-324, 1e-310, -1.0, f64::NAN, f64::INFINITY] {
        let r = Probe::new(&lat, Field::Velocity(0), &[0.3], h0);
        assert!(matches!(r, Err(Error::OutOfRange { name: "h0", .. })), "{h0}: {r:?}");
    }
    let lat = Lattice::<f32, 1>::new([5], [1.0]).unwrap();
    for h0 in [0.0_f32, 1e-40, 1e-45] {
        assert!(Probe::new(&lat, Field::Velocity(0), &[0.3], h0).is_err(), "{h0}");
    }
    // A probe on a particle does not interpolate and needs no support.
    assert!(Probe::new(&lat, Field::Velocity(0), &[0.25], 0.0).is_ok());
}

/// Item 9: the operator build on a bar of length 1e-323 (spacing and `h0` denormal) returns an
/// error at once instead of growing a support that cannot grow.
#[test]
fn item_9_denormal_bar_is_refused_not_a_hang() {
    let mut p = tsph::cases::bar(1e-323, 3, elastic(), 1.0, 1e-3, 1e-3, Kernel::default()).unwrap();
    p.allow_unstable = true;
    let mut ws = Box::new(Workspace::<f64, 1, N, E>::new());
    assert!(Solver::new(p, &mut ws).is_err());
}

/// Item 10: Taylor-Galerkin in 3D is refused with an error at `Solver::new` (it used to index out
/// of bounds in the element geometry).
#[test]
fn item_10_taylor_galerkin_3d_is_an_error() {
    let lat = Lattice::<f64, 3>::new([3, 3, 3], [1.0, 1.0, 1.0]).unwrap();
    for mass in [Mass::Lumped, Mass::Consistent { tolerance: 1e-10, max_iterations: 50 }] {
        let p = Problem {
            lattice: lat,
            material: Material { poisson: 0.3, ..elastic() },
            materials: tsph::Materials::new(),
            boundary: Boundary::new(),
            dt: 1e-5,
            kernel: Kernel::default(),
            method: Method::TaylorGalerkin { mass, diagonal: Diagonal::Up },
            allow_unstable: true,
            limiter: tsph::Limiter::None,
        };
        let mut ws = Box::new(Workspace::<f64, 3, N, E>::new());
        let mut fem = Box::new(tsph::FemWorkspace::<f64, N, E>::new());
        let r = match mass {
            Mass::Lumped => Solver::new(p, &mut ws).map(|_| ()),
            _ => Solver::with_fem(p, &mut ws, &mut fem).map(|_| ()),
        };
        assert!(matches!(r, Err(Error::Invalid { .. })), "{r:?}");
    }
}

/// Item 12: a step counter restored at `u64::MAX` gives an error on the next step, not an
/// overflow panic (debug) or a wrapped step number (release); the state is unchanged.
#[test]
fn item_12_step_counter_at_its_maximum() {
    let p = tsph::cases::bar(1.0, 20, elastic(), 1.0, 2.5e-3, 1e-5, Kernel::default()).unwrap();
    let mut ws = Box::new(Workspace::<f64, 1, N, E>::new());
    let mut s = Solver::new(p, &mut ws).unwrap();
    let real = s.real().iter().collect::<Vec<_>>();
    let disp = s.displacement().to_vec();
    s.restore(u64::MAX, &real, &disp).unwrap();
    assert!(matches!(s.step(), Err(Error::Invalid { .. })));
    assert_eq!(s.steps(), u64::MAX);
    s.restore(u64::MAX - 1, &real, &disp).unwrap();
    assert!(s.step().is_ok());
    assert_eq!(s.steps(), u64::MAX);

    let bar = NewmarkBar {
        length: 1.0,
        nodes: 20,
        material: elastic(),
        loading: TimeFunction::Pulse { value: 1.0, duration: 2.5e-3 },
        dt: 1e-5,
    };
    let mut nws = Box::new(NewmarkWorkspace::<f64, N>::new());
    let mut nm = Newmark::new(bar, &mut nws).unwrap();
    let state: Vec<Vec<f64>> = nm.state().iter().map(|a| a.to_vec()).collect();
    let arrays: [&[f64]; 7] = core::array::from_fn(|k| state[k].as_slice());
    nm.restore(u64::MAX, arrays).unwrap();
    assert!(matches!(nm.step(), Err(Error::Invalid { .. })));
    assert_eq!(nm.steps(), u64::MAX);
}

/// Item 12: `Lattice::linear_index` with huge indices saturates instead of overflowing; the
/// index is past the end of the set (so any checked access fails cleanly).
#[test]
fn item_12_linear_index_with_huge_indices() {
    let lat = Lattice::<f64, 3>::new([4, 5, 6], [1.0, 1.0, 1.0]).unwrap();
    for m in [[usize::MAX; 3], [0, 0, usize::MAX], [usize::MAX, 0, 0], [1 << 62, 1 << 62, 1 << 62]] {
        for set in [Set::Real, Set::Virtual] {
            assert!(lat.linear_index(set, &m) >= lat.len(set), "{m:?}");
        }
    }
    // In range it is the usual x-fastest index.
    assert_eq!(lat.linear_index(Set::Real, &[1, 2, 3]), 1 + 4 * (2 + 5 * 3));
}
