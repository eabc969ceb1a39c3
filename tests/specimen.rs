//! The 2D plane-strain specimen (section 4.2) on the core: boundary conditions, mirror symmetry,
//! energy. Expected values say where they come from.

use tsph::{Boundary, Face, Kernel, Lattice, Material, Model, Perzyna, Problem, Solver, TimeFunction, Workspace};

const N: usize = 2048;
const E: usize = 16384;
type Ws = Workspace<f64, 2, N, E>;

fn material(model: Model<f64>) -> Material<f64> {
    Material { density: 2000.0, young: 8e7, poisson: 0.3, model }
}

fn perzyna() -> Model<f64> {
    Model::Perzyna(Perzyna {
        yield_stress: 5e5,
        hardening: -8e6,
        fluidity: 25.0,
        exponent: 1.0,
        residual_yield: 1e5,
    })
}

/// The paper's half specimen (as read in docs/method.md): x = 0 symmetry, x = W free, y = 0 fixed,
/// y = H pressed down at 1 m/s for 8 ms with sxy = 0.
fn specimen(nx: usize, ny: usize, dt: f64, model: Model<f64>) -> Problem<f64, 2> {
    tsph::cases::specimen(0.5, 1.0, nx, ny, material(model), 1.0, 8e-3, dt, Kernel::default()).unwrap()
}

/// Each prescribed component holds exactly after every step, corners included.
#[test]
fn boundary_values_hold_after_every_step() {
    let mut ws = Ws::boxed();
    let mut s = Solver::new(specimen(21, 41, 4e-5, perzyna()), &mut ws).unwrap();
    let (nx, ny) = (21, 41);
    for _ in 0..250 {
        s.step().unwrap();
        let t = s.time();
        let top_v = if t < 8e-3 * (1.0 - 1e-9) { -1.0 } else { 0.0 };
        let r: Vec<_> = s.real().iter().collect();
        for j in 0..ny {
            let axis = &r[nx * j];
            let free = &r[nx - 1 + nx * j];
            assert_eq!(axis.v[0], 0.0, "symmetry vx at j = {j}");
            assert_eq!(axis.s[3], 0.0, "symmetry sxy at j = {j}");
            assert_eq!(free.s[0], 0.0, "free sxx at j = {j}");
            assert_eq!(free.s[3], 0.0, "free sxy at j = {j}");
        }
        for i in 0..nx {
            let bottom = &r[i];
            let top = &r[i + nx * (ny - 1)];
            assert_eq!(bottom.v, [0.0; 3], "fixed bottom at i = {i}");
            assert_eq!(top.v[1], top_v, "top vy at i = {i}, t = {t}");
            assert_eq!(top.s[3], 0.0, "top sxy at i = {i}");
        }
    }
}

/// A full specimen (both sides free) under a symmetric load is mirror symmetric about x = W/2 to
/// round-off: sxx, syy, szz, vy and evp even, vx and sxy odd.
#[test]
fn full_specimen_is_mirror_symmetric() {
    let (nx, ny) = (41, 41);
    let mut p = specimen(nx, ny, 4e-5, perzyna());
    p.lattice = Lattice::new([nx, ny], [1.0, 1.0]).unwrap();
    let mut b = Boundary::new();
    b.traction_free(Face::low(0), 2).unwrap();
    b.traction_free(Face::high(0), 2).unwrap();
    b.velocity(Face::high(1), 1, TimeFunction::Pulse { value: -1.0, duration: 8e-3 }).unwrap();
    b.stress(Face::high(1), 3, TimeFunction::Constant(0.0)).unwrap();
    b.fixed(Face::low(1), 2).unwrap();
    p.boundary = b;
    let mut ws = Ws::boxed();
    let mut s = Solver::new(p, &mut ws).unwrap();
    let mut yielded = false;
    for _ in 0..250 {
        s.step().unwrap();
    }
    let r: Vec<_> = s.real().iter().collect();
    for j in 0..ny {
        for i in 0..nx {
            let (a, m) = (&r[i + nx * j], &r[nx - 1 - i + nx * j]);
            let tol = 1e-9 * 1e6;
            for c in [0, 1, 2] {
                assert!((a.s[c] - m.s[c]).abs() < tol, "s{c} at ({i},{j}): {} {}", a.s[c], m.s[c]);
            }
            assert!((a.s[3] + m.s[3]).abs() < tol, "sxy at ({i},{j})");
            assert!((a.v[0] + m.v[0]).abs() < 1e-9, "vx at ({i},{j})");
            assert!((a.v[1] - m.v[1]).abs() < 1e-9, "vy at ({i},{j})");
            assert!((a.evp - m.evp).abs() < 1e-12, "evp at ({i},{j})");
            yielded |= a.evp > 0.0;
        }
    }
    assert!(yielded, "the test should exercise the viscoplastic source");
}

/// Stability of the elastic specimen to 40 ms: after the pulse (t >= 8 ms) every boundary does
/// no work (top and bottom v_y = 0 or v = 0, sxy = 0 on top and axis, free side traction free),
/// so the exact energy is constant. The scheme may only lose energy: it never rises more than
/// 0.1 % above its value at 8 ms (a growing mode, checkerboard or other, would make it grow), and
/// it loses less than 10 % in 32 ms (it is not smothered by dissipation either).
#[test]
fn elastic_energy_does_not_grow() {
    let mut ws = Ws::boxed();
    let mut s = Solver::new(specimen(21, 41, 4e-5, Model::Elastic), &mut ws).unwrap();
    for _ in 0..200 {
        s.step().unwrap();
    }
    let e8 = s.energy().total();
    assert!(e8 > 0.0);
    for n in 200..1000 {
        s.step().unwrap();
        let e = s.energy().total();
        assert!(e <= e8 * 1.001, "step {n}: energy {e} above {e8}");
        assert!(e >= 0.9 * e8, "step {n}: energy {e} fell below 90 % of {e8}");
    }
}

/// The 2D corner particles need a grown support (one virtual neighbour only): the solver builds
/// and runs on the smallest lattice that can carry gradients, 3 x 3.
#[test]
fn smallest_lattice_runs() {
    let mut ws = Ws::boxed();
    let mut s = Solver::new(specimen(3, 3, 1e-4, perzyna()), &mut ws).unwrap();
    for _ in 0..50 {
        s.step().unwrap();
    }
    assert!(s.real().iter().all(|f| f.s.iter().all(|x| x.is_finite())));
}
