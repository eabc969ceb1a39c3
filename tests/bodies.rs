//! Bodies of other shapes than the lattice's box ([`Lattice::with_body`]): absent particles, clipped
//! volumes, and the step on them.

use crate::common;

use common::{big_stack, tsph_problem};
use tsph::shape::{Primitive, Shape};
use tsph::{Boundary, Face, Fields, Lattice, Limiter, Material, Model, Set, Solver, TimeFunction, Workspace};

fn material() -> Material<f64> {
    Material { density: 2000.0, young: 8e7, poisson: 0.25, model: Model::Elastic }
}

/// A smooth initial velocity of lattice-index coordinates `(i, j)` of the body (the same numbers
/// wherever the body sits in the lattice).
fn initial(i: usize, j: usize) -> Fields<f64> {
    let (x, y) = (i as f64 / 10.0, j as f64 / 20.0);
    let mut f = Fields::ZERO;
    f.v[0] = 0.1 * libm::sin(3.0 * x) * libm::cos(2.0 * y);
    f.v[1] = 0.05 * libm::cos(x + y);
    f.s[0] = 1e3 * x * y;
    f
}

/// Runs `steps` steps of a free body (no conditions) from [`initial`], on lattice `lat` whose
/// body's low corner is the node `origin`; returns the real particles' fields by body index.
fn run_free(lat: Lattice<f64, 2>, origin: [usize; 2], body: [usize; 2], limiter: Limiter, steps: usize) -> Vec<Fields<f64>> {
    let dx = lat.spacing()[0];
    let c = (8e7 * 1.2 / 2000.0f64).sqrt(); // P-wave speed for nu = 0.25 in plane strain
    let p = tsph_problem(lat, material(), Boundary::new(), 0.5 * dx / c, limiter);
    let need = p.requirements().unwrap();
    let mut ws = Workspace::<f64, 2, 800, 4096>::boxed();
    assert!(need.fits::<800, 4096>(), "{need:?}");
    let mut s = Solver::new(p, &mut ws).unwrap();
    let n = lat.counts();
    let mut real = vec![Fields::ZERO; lat.len(Set::Real)];
    for (k, f) in real.iter_mut().enumerate() {
        let m = lat.multi_index(Set::Real, k);
        if m[0] >= origin[0] && m[1] >= origin[1] && m[0] - origin[0] < body[0] && m[1] - origin[1] < body[1] {
            *f = initial(m[0] - origin[0], m[1] - origin[1]);
        }
    }
    s.restore(0, &real, &vec![[0.0; 2]; real.len()]).unwrap();
    for _ in 0..steps {
        s.step().unwrap();
    }
    let mut out = Vec::new();
    for j in 0..body[1] {
        for i in 0..body[0] {
            let k = (origin[1] + j) * n[0] + origin[0] + i;
            out.push(s.real().get(k).unwrap());
        }
    }
    out
}

/// Expected (translation invariance of the lattice operators, which are formed from exact lattice
/// offsets): a box body of 11 x 21 nodes inside a 21 x 31 lattice, its faces on lattice lines,
/// gives the same bits as the 11 x 21 lattice itself, with the paper's scheme and the limited one;
/// the particles outside it stay exactly zero.
#[test]
fn a_box_body_inside_a_larger_lattice_is_the_smaller_lattice() {
    big_stack(|| {
        let dx = 0.025;
        let small = Lattice::<f64, 2>::new([11, 21], [10.0 * dx, 20.0 * dx]).unwrap();
        let big = Lattice::<f64, 2>::new([21, 31], [20.0 * dx, 30.0 * dx]).unwrap();
        let mut s = Shape::<2>::new();
        s.primitive(Primitive::Box { lo: [4.0 * dx, 5.0 * dx], hi: [14.0 * dx, 25.0 * dx] }).unwrap();
        let body = big.with_body(s).unwrap();
        // Volumes: the body's faces get half cells, its corners quarter cells, as the small
        // lattice's, to the bit; the particles outside none.
        for j in 0..21 {
            for i in 0..11 {
                let a = small.volume(Set::Real, j * 11 + i);
                let b = body.volume(Set::Real, (j + 5) * 21 + i + 4);
                assert_eq!(a.to_bits(), b.to_bits(), "real ({i}, {j})");
            }
        }
        assert!(!body.present(Set::Real, 0) && !body.present(Set::Virtual, 0));
        assert_eq!((0..body.len(Set::Real)).filter(|&k| body.present(Set::Real, k)).count(), 11 * 21);
        assert_eq!((0..body.len(Set::Virtual)).filter(|&k| body.present(Set::Virtual, k)).count(), 10 * 20);
        for limiter in [Limiter::None, Limiter::MONOTONE] {
            let a = run_free(small, [0, 0], [11, 21], limiter, 40);
            let b = run_free(body, [4, 5], [11, 21], limiter, 40);
            for (k, (x, y)) in a.iter().zip(b.iter()).enumerate() {
                for (p, q) in x.s.iter().chain(x.v.iter()).zip(y.s.iter().chain(y.v.iter())) {
                    assert_eq!(p.to_bits(), q.to_bits(), "{limiter:?}: particle {k}: {p} vs {q}");
                }
            }
            assert!(a.iter().any(|f| f.v[0] != 0.0));
        }
    });
}

/// Expected: the particle volumes of a plate with a hole (a quarter model: the hole's centre at
/// the lattice's corner) sum to `W H - pi a^2 / 4` in each set, to 1e-12 (closed forms, 20
/// spacings per radius), and no cell that a hole cuts has a volume fraction of zero with a
/// particle present.
#[test]
fn holed_plate_volumes() {
    let (a, w) = (0.01, 0.08);
    let lat = Lattice::<f64, 2>::new([161, 161], [w, w]).unwrap();
    let mut s = Shape::<2>::new();
    let plate = s.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [w, w] }).unwrap();
    let hole = s.primitive(Primitive::Ball { center: [0.0, 0.0], radius: a }).unwrap();
    s.difference(plate, hole).unwrap();
    let body = lat.with_body(s).unwrap();
    let exact = w * w - core::f64::consts::PI * a * a / 4.0;
    for set in [Set::Real, Set::Virtual] {
        let v: f64 = (0..body.len(set)).map(|i| body.volume(set, i)).sum();
        assert!(((v - exact) / exact).abs() < 1e-12, "{set}: {v} vs {exact}");
    }
    // The node at the hole's centre is inside the hole: absent.
    assert!(!body.present(Set::Real, 0));
}

/// Expected (no work is done on a free body, and the paper's scheme only dissipates): a plate with
/// a square hole whose sides lie on lattice lines, every face and the hole's surface traction free
/// (the surface condition), rings from a smooth initial velocity without its kinetic + strain
/// energy ever rising above the initial value (0.1 % allowed) over 400 steps at Courant number
/// 0.5, with both schemes; the particles in the hole stay exactly zero.
///
/// (A hole whose surface cuts cells: `a_plate_with_a_circular_hole_rings_without_blowing_up`.)
#[test]
fn a_plate_with_a_square_hole_rings_without_gaining_energy() {
    big_stack(|| {
        let lat = Lattice::<f64, 2>::new([21, 21], [0.5, 0.5]).unwrap();
        let mut s = Shape::<2>::new();
        let plate = s.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [0.5, 0.5] }).unwrap();
        let hole = s.primitive(Primitive::Box { lo: [0.15, 0.2], hi: [0.35, 0.3] }).unwrap();
        s.difference(plate, hole).unwrap();
        let body = lat.with_body(s).unwrap();
        let dx = body.spacing()[0];
        let c = (8e7 * 1.2 / 2000.0f64).sqrt();
        let mut b = Boundary::new();
        for f in [Face::low(0), Face::high(0), Face::low(1), Face::high(1)] {
            b.traction_free(f, 2).unwrap();
        }
        b.surface(TimeFunction::Constant(0.0)).unwrap();
        for limiter in [Limiter::None, Limiter::MONOTONE] {
            let p = tsph_problem(body, material(), b.clone(), 0.5 * dx / c, limiter);
            let mut ws = Workspace::<f64, 2, 441, 8192>::boxed();
            let mut solver = Solver::new(p, &mut ws).unwrap();
            let mut real = vec![Fields::ZERO; 441];
            for (k, f) in real.iter_mut().enumerate() {
                if body.present(Set::Real, k) {
                    let m = body.multi_index(Set::Real, k);
                    *f = initial(m[0], m[1]);
                    f.s[0] = 0.0;
                }
            }
            solver.restore(0, &real, &vec![[0.0; 2]; 441]).unwrap();
            let e0 = solver.energy().total();
            let mut emax: f64 = 0.0;
            for _ in 0..400 {
                solver.step().unwrap();
                emax = emax.max(solver.energy().total());
            }
            assert!(emax.is_finite() && emax <= e0 * 1.001, "{limiter:?}: energy grew: {e0} -> max {emax}");
            assert!(solver.energy().total() > 0.1 * e0, "{limiter:?}: {e0} -> {}", solver.energy().total());
            for k in 0..441 {
                if !body.present(Set::Real, k) {
                    let f = solver.real().get(k).unwrap();
                    assert!(f.v.iter().chain(f.s.iter()).all(|x| *x == 0.0));
                }
            }
        }
    });
}

/// Expected: the surface condition leaves `sigma . n = t n` on a surface particle and keeps the
/// stress in the tangent plane: on the rim of a circular hole, a uniaxial stress becomes the
/// traction `t n`, with the tangential part `t_dir . sigma . t_dir` unchanged.
#[test]
fn the_surface_condition_sets_the_traction_in_the_local_frame() {
    let lat = Lattice::<f64, 2>::new([41, 41], [1.0, 1.0]).unwrap();
    let mut s = Shape::<2>::new();
    let plate = s.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [1.0, 1.0] }).unwrap();
    let hole = s.primitive(Primitive::Ball { center: [0.5, 0.5], radius: 0.2 }).unwrap();
    s.difference(plate, hole).unwrap();
    let body = lat.with_body(s).unwrap();
    let mut b = Boundary::new();
    b.surface(TimeFunction::Constant(-3.0)).unwrap();
    let mut fields = vec![Fields::ZERO; body.len(Set::Real)];
    for f in fields.iter_mut() {
        f.s = [5.0, -2.0, 1.5, 0.7, 0.0, 0.0];
    }
    let before = fields.clone();
    b.apply(&body, 0.0, &mut fields);
    let mut surface = 0;
    for (i, (f, g)) in fields.iter().zip(before.iter()).enumerate() {
        if !body.on_surface(i) {
            assert_eq!(f.s, g.s, "particle {i} is not on the surface");
            continue;
        }
        surface += 1;
        let n = body.surface_normal(i);
        let t = [-n[1], n[0]];
        let (sxx, syy, sxy) = (f.s[0], f.s[1], f.s[3]);
        let tr = [sxx * n[0] + sxy * n[1], sxy * n[0] + syy * n[1]];
        assert!((tr[0] + 3.0 * n[0]).abs() < 1e-12 && (tr[1] + 3.0 * n[1]).abs() < 1e-12, "{i}: {tr:?} vs -3 {n:?}");
        let tt = |s: &[f64; 6]| t[0] * t[0] * s[0] + 2.0 * t[0] * t[1] * s[3] + t[1] * t[1] * s[1];
        assert!((tt(&f.s) - tt(&g.s)).abs() < 1e-12);
        assert_eq!(f.s[2], 1.5);
    }
    // The rim of a hole of 8 spacings radius: about 2 pi 8 cut cells.
    assert!(surface > 40 && surface < 80, "{surface}");
}

/// Expected (no work is done on a free body): a 1 m plate on 41 x 41 particles with a circular
/// hole off the lattice's symmetry (radius 0.13 m, centre (0.503, 0.488) m), every face and the
/// hole's surface traction free, rings from a smooth initial velocity for 1000 steps at Courant
/// number 0.5 with both schemes, finite throughout. This is a bound on a known defect, not the
/// exact answer: the energy should never rise, but on a curved surface the scheme gains up to
/// +2.7 % in the first hundred steps (measured: paper's scheme 1.027, limited 1.026 of the
/// initial energy; the square hole on lattice lines +2 to +3 % on the same lattice) and keeps
/// gaining slowly over thousands of steps (docs/case-files.md, "Bodies"); the bound, 1.06, fails
/// for the closure used before cells with a corner outside the body were dropped (the energy
/// tripled within 50 steps).
#[test]
fn a_plate_with_a_circular_hole_rings_without_blowing_up() {
    big_stack(|| {
        let lat = Lattice::<f64, 2>::new([41, 41], [1.0, 1.0]).unwrap();
        let mut s = Shape::<2>::new();
        let plate = s.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [1.0, 1.0] }).unwrap();
        let hole = s.primitive(Primitive::Ball { center: [0.503, 0.488], radius: 0.13 }).unwrap();
        s.difference(plate, hole).unwrap();
        let body = lat.with_body(s).unwrap();
        let dx = body.spacing()[0];
        let c = (8e7 * 1.2 / 2000.0f64).sqrt();
        let mut b = Boundary::new();
        for f in [Face::low(0), Face::high(0), Face::low(1), Face::high(1)] {
            b.traction_free(f, 2).unwrap();
        }
        b.surface(TimeFunction::Constant(0.0)).unwrap();
        let n = body.len(Set::Real);
        for limiter in [Limiter::None, Limiter::MONOTONE] {
            let p = tsph_problem(body, material(), b.clone(), 0.5 * dx / c, limiter);
            let mut ws = Workspace::<f64, 2, 1681, 65536>::boxed();
            let mut solver = Solver::new(p, &mut ws).unwrap();
            let mut real = vec![Fields::ZERO; n];
            for (k, f) in real.iter_mut().enumerate() {
                if body.present(Set::Real, k) {
                    let x = body.position(Set::Real, k);
                    f.v[0] = 0.1 * libm::sin(3.0 * x[0]) * libm::cos(2.0 * x[1]);
                    f.v[1] = 0.05 * libm::cos(x[0] + x[1]);
                }
            }
            solver.restore(0, &real, &vec![[0.0; 2]; n]).unwrap();
            let e0 = solver.energy().total();
            let mut emax: f64 = 0.0;
            for _ in 0..1000 {
                solver.step().unwrap();
                emax = emax.max(solver.energy().total());
            }
            assert!(emax.is_finite() && emax <= 1.06 * e0, "{limiter:?}: energy grew: {e0} -> max {emax}");
        }
    });
}

/// Expected (geometry): where a hole's rim meets a face of the lattice's box (a quarter model's
/// symmetry face), the rim's node takes the hole's outward normal (into the hole), not the box
/// face's, which the face's own conditions govern: at `(a, 0)` the normal is `(-1, 0)`, at
/// `(0, a)` it is `(0, -1)`; a node on the box face away from the hole is not a surface particle.
#[test]
fn a_rim_node_on_a_box_face_takes_the_hole_normal() {
    let (a, w) = (0.01, 0.04);
    let lat = Lattice::<f64, 2>::new([41, 41], [w, w]).unwrap();
    let mut s = Shape::<2>::new();
    let plate = s.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [w, w] }).unwrap();
    let hole = s.primitive(Primitive::Ball { center: [0.0, 0.0], radius: a }).unwrap();
    s.difference(plate, hole).unwrap();
    let body = lat.with_body(s).unwrap();
    let at = |x: usize, y: usize| y * 41 + x;
    for (i, want) in [(at(10, 0), [-1.0, 0.0]), (at(0, 10), [0.0, -1.0])] {
        assert!(body.on_surface(i), "{i}");
        let n = body.surface_normal(i);
        assert!((n[0] - want[0]).abs() < 1e-4 && (n[1] - want[1]).abs() < 1e-4, "{i}: {n:?}");
    }
    assert!(!body.on_surface(at(30, 0)));
}
