//! Conditions on named parts of a body's surface ([`Condition::part`]): the surface measure each
//! real particle owns, loads that integrate to the traction times the area (the force of a
//! uniform pressure on a closed surface vanishes, on a quarter or half circle it is the
//! pressure times the chord), and the components in the surface's local frame.

use tsph::shape::{Primitive, Shape, MAX_DEPTH};
use tsph::boundary::ALL_PARTS;
use tsph::{Boundary, Component, Condition, Face, Fields, Lattice, Set, TimeFunction};

/// The load of a traction `t` (normal, tension positive) on the part `part` of `lat`'s surface,
/// as the conditions apply it: `sum_i share_i t A_i n_i` over the particles the condition
/// reaches (`A_i` the surface measure in particle `i`'s Voronoi cell, `n_i` its outward normal,
/// `share_i` its share of the part), and the part's measure `sum_i share_i A_i`.
fn load<const D: usize>(lat: &Lattice<f64, D>, part: u16, t: f64) -> ([f64; 3], f64, usize) {
    let c = Condition::on_surface(part, Component::Surface, TimeFunction::Constant(t));
    let (mut f, mut area, mut count) = ([0.0; 3], 0.0, 0);
    for i in 0..lat.len(Set::Real) {
        if !c.reaches(lat, i) {
            continue;
        }
        count += 1;
        let (a, _) = lat.surface_measure(i, ALL_PARTS, MAX_DEPTH);
        let s = lat.surface_share(i, part);
        let n = lat.surface_normal(i);
        for k in 0..3 {
            f[k] += s * t * a * n[k];
        }
        area += s * a;
    }
    (f, area, count)
}

fn plate_minus_ball(n: usize, center: [f64; 2], r: f64) -> (Lattice<f64, 2>, u16) {
    let lat = Lattice::<f64, 2>::new([n, n], [1.0, 1.0]).unwrap();
    let mut s = Shape::<2>::new();
    let plate = s.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [1.0, 1.0] }).unwrap();
    let hole = s.primitive(Primitive::Ball { center, radius: r }).unwrap();
    s.difference(plate, hole).unwrap();
    (lat.with_body(s).unwrap(), 1 << hole)
}

/// Expected (Gauss: the outward normal integrates to zero over a closed curve): a uniform
/// pressure on the whole rim of a circular hole (radius 0.2 m on a 41 x 41 lattice of a 1 m
/// plate, 8 spacings per radius, off the lattice's symmetry and centred; 0.13 m on 81 x 81)
/// sums to no force, below 1e-4 of `p` times the perimeter (measured 5e-5 to 6.5e-5: the
/// tangent segments at the leaves of the halving); the shares sum to the perimeter `2 pi r`
/// within 1e-4 (measured 4e-7 to 8e-5).
#[test]
fn a_pressure_on_a_closed_rim_sums_to_no_force() {
    for (n, c, r) in [(41, [0.503, 0.488], 0.2), (81, [0.5123, 0.4771], 0.13), (41, [0.5, 0.5], 0.2)] {
        let (lat, part) = plate_minus_ball(n, c, r);
        let p = 1.0e6;
        let (f, area, count) = load(&lat, part, -p);
        let perimeter = 2.0 * core::f64::consts::PI * r;
        eprintln!("closed rim n {n} r {r}: {count} particles, measure {area:.6e} vs {perimeter:.6e} ({:+.2e}), force ({:.3e}, {:.3e}) / (p L) = {:.2e}", area / perimeter - 1.0, f[0], f[1], f[0].hypot(f[1]) / (p * perimeter));
        assert!((area / perimeter - 1.0).abs() < 1e-4, "{area} vs {perimeter}");
        assert!(f[0].hypot(f[1]) < 1e-4 * p * perimeter, "{f:?}");
    }
}

/// Expected (the force of a uniform pressure `p` on an arc is `p` times the chord, normal to
/// it): on the inner rim of a quarter annulus (radii a = 0.5 m and b = 1 m, the quarter in the
/// lattice's box `[0, 1]^2`, 10, 20 and 40 spacings per radius) the load is `p a (1, 1)` (chord
/// `a sqrt 2`) within 0.5 % (measured -1.3e-3, -3.3e-4, -8.8e-5: second order); on the half
/// circle of a hole centred on the face `x = 0` (8 and 16 spacings per radius) it is `p 2 a`
/// along `+x` within 0.5 % (measured -2.0e-3 at 8), across it below 5e-4 (2.4e-4); and the
/// outer rim, free, is not reached.
#[test]
fn a_pressure_on_an_arc_is_the_pressure_times_the_chord() {
    for n in [21, 41, 81] {
        let lat = Lattice::<f64, 2>::new([n, n], [1.0, 1.0]).unwrap();
        let mut s = Shape::<2>::new();
        let outer = s.primitive(Primitive::Ball { center: [0.0, 0.0], radius: 1.0 }).unwrap();
        let inner = s.primitive(Primitive::Ball { center: [0.0, 0.0], radius: 0.5 }).unwrap();
        s.difference(outer, inner).unwrap();
        let lat = lat.with_body(s).unwrap();
        let p = 2.0e6;
        let (f, area, count) = load(&lat, 1 << inner, -p);
        let a = 0.5;
        eprintln!(
            "quarter annulus {n}: {count} particles, measure {area:.6e} vs {:.6e}, force ({:.6e}, {:.6e}) vs {:.6e}: {:+.3e} {:+.3e}",
            a * core::f64::consts::FRAC_PI_2,
            f[0],
            f[1],
            p * a,
            f[0] / (p * a) - 1.0,
            f[1] / (p * a) - 1.0
        );
        assert!((f[0] / (p * a) - 1.0).abs() < 5e-3 && (f[1] / (p * a) - 1.0).abs() < 5e-3, "{f:?}");
        assert!((area / (a * core::f64::consts::FRAC_PI_2) - 1.0).abs() < 1e-4, "{area}");
        // No particle of the outer rim is reached.
        let c = Condition::on_surface(1 << inner, Component::Surface, TimeFunction::Constant(-p));
        for i in 0..lat.len(Set::Real) {
            if c.reaches(&lat, i) {
                let x = lat.position(Set::Real, i);
                assert!(x[0].hypot(x[1]) < 0.5 + 1.5 / (n - 1) as f64, "{x:?}");
            }
        }
    }
    for n in [41, 81] {
        let lat = Lattice::<f64, 2>::new([n, 2 * n - 1], [0.5, 1.0]).unwrap();
        let mut s = Shape::<2>::new();
        let plate = s.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [0.5, 1.0] }).unwrap();
        let hole = s.primitive(Primitive::Ball { center: [0.0, 0.5], radius: 0.1 }).unwrap();
        s.difference(plate, hole).unwrap();
        let lat = lat.with_body(s).unwrap();
        let p = 1.0e5;
        let (f, _, count) = load(&lat, 1 << hole, -p);
        eprintln!("half circle {n}: {count} particles, force ({:.6e}, {:.3e}) vs {:.6e}: {:+.3e}", f[0], f[1], p * 0.2, f[0] / (p * 0.2) - 1.0);
        assert!((f[0] / (p * 0.2) - 1.0).abs() < 5e-3 && f[1].abs() < 5e-4 * p * 0.2, "{f:?}");
    }
}

/// Expected: a condition on a part reaches the particles whose nearest surface is the part's
/// (and, for a traction, those whose cell holds some of it), so that two parts together reach
/// every surface particle and nothing else; on a particle where the two meet (a hole's rim
/// running into a notch's flank) their shares sum to one, and a pressure on one part and
/// another on the other add up there: `sigma_nn = -(1 share_1 + 3 share_2)`.
#[test]
fn parts_split_the_surface() {
    // A plate with a hole whose rim runs into a notch (a polygon) cut from the top: junctions.
    let lat = Lattice::<f64, 2>::new([41, 41], [1.0, 1.0]).unwrap();
    let mut s = Shape::<2>::new();
    let plate = s.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [1.0, 1.0] }).unwrap();
    let hole = s.primitive(Primitive::Ball { center: [0.5, 0.5], radius: 0.2 }).unwrap();
    let cut = s.difference(plate, hole).unwrap();
    let notch = s.polygon(&[[0.45, 0.6], [0.57, 0.6], [0.57, 1.1], [0.45, 1.1], [0.45, 0.6]]).unwrap();
    s.difference(cut, notch).unwrap();
    let lat = lat.with_body(s).unwrap();
    let (ph, pn) = (1u16 << hole, 1u16 << notch);
    let mut junctions = 0;
    let mut b = Boundary::new();
    b.push(Condition::on_surface(ph, Component::Surface, TimeFunction::Constant(-1.0))).unwrap();
    b.push(Condition::on_surface(pn, Component::Surface, TimeFunction::Constant(-3.0))).unwrap();
    let mut fields = vec![Fields::<f64>::ZERO; lat.len(Set::Real)];
    b.apply(&lat, 0.0, &mut fields);
    let (ch, cn) = (b.conditions()[0], b.conditions()[1]);
    for (i, f) in fields.iter().enumerate() {
        let (rh, rn) = (ch.reaches(&lat, i), cn.reaches(&lat, i));
        if lat.on_surface(i) {
            assert!(rh || rn, "surface particle {i} in no part");
        } else {
            assert!(!rh && !rn);
        }
        if rh && rn {
            junctions += 1;
            let (sh, sn) = (lat.surface_share(i, ph), lat.surface_share(i, pn));
            assert!((sh + sn - 1.0).abs() < 1e-9, "{i}: {sh} + {sn}");
            let n = lat.surface_normal(i);
            let tr = [f.s[0] * n[0] + f.s[3] * n[1], f.s[3] * n[0] + f.s[1] * n[1]];
            let tn = tr[0] * n[0] + tr[1] * n[1];
            assert!((tn - (-sh - 3.0 * sn)).abs() < 1e-12, "{i}: {tn} vs {sh}, {sn}");
        }
    }
    // The flank x = 0.45 meets the rim inside one cell (the other junction, at x = 0.57,
    // falls within 2e-4 m of a cell's edge).
    assert!(junctions >= 1, "{junctions}");
}

/// Expected (the definitions of the local-frame components): on the rim of a hole, a normal
/// velocity sets `v . n` and keeps the tangential velocity; a slip condition zeroes the
/// tangential traction and keeps the normal one; a shear traction (2D) gives `sigma . n =
/// t_n n + t_s s`; the absorbing pairs leave `t + Z v = 0` along the normal and the tangent
/// and keep the outgoing characteristic `t - Z v`.
#[test]
fn local_frame_components() {
    let (lat, part) = plate_minus_ball(41, [0.503, 0.488], 0.2);
    let start = |i: usize| {
        let mut f = Fields::<f64>::ZERO;
        f.s = [5.0 + i as f64 * 0.01, -2.0, 1.5, 0.7, 0.0, 0.0];
        f.v = [0.3, -0.8, 0.0];
        f
    };
    let tr = |f: &Fields<f64>, n: &[f64; 3]| [f.s[0] * n[0] + f.s[3] * n[1], f.s[3] * n[0] + f.s[1] * n[1]];
    let rim: Vec<usize> = (0..lat.len(Set::Real)).filter(|&i| Condition::on_surface(part, Component::SurfaceVelocity(0), TimeFunction::Constant(0.0)).reaches(&lat, i)).collect();
    assert!(rim.len() > 40, "{}", rim.len());
    let apply = |comps: &[(Component, f64)]| {
        let mut b = Boundary::new();
        for &(c, v) in comps {
            b.push(Condition::on_surface(part, c, TimeFunction::Constant(v))).unwrap();
        }
        b.validate::<2>().unwrap();
        let mut fields: Vec<Fields<f64>> = (0..lat.len(Set::Real)).map(start).collect();
        b.apply(&lat, 0.0, &mut fields);
        fields
    };
    let vel = apply(&[(Component::SurfaceVelocity(0), -0.25), (Component::SurfaceSlip, 0.0)]);
    let shear = apply(&[(Component::Surface, -2.0), (Component::SurfaceShear, 0.5)]);
    let (zp, zs) = (4.0e5, 2.0e5);
    let abs = apply(&[(Component::SurfaceAbsorbing(0), zp), (Component::SurfaceAbsorbing(1), zs)]);
    for &i in &rim {
        let n = lat.surface_normal(i);
        let s = [-n[1], n[0]];
        let f0 = start(i);
        let (t0, v0) = (tr(&f0, &n), f0.v);
        let dn = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
        let (n2, v2) = ([n[0], n[1]], [v0[0], v0[1]]);
        // Normal velocity and slip.
        let f = &vel[i];
        let (t, v) = (tr(f, &n), [f.v[0], f.v[1]]);
        assert!((dn(v, n2) + 0.25).abs() < 1e-14 && (dn(v, s) - dn(v2, s)).abs() < 1e-14);
        assert!(dn(t, s).abs() < 1e-12 && (dn(t, n2) - dn(t0, n2)).abs() < 1e-12);
        // Traction with shear.
        let t = tr(&shear[i], &n);
        assert!((dn(t, n2) + 2.0).abs() < 1e-12 && (dn(t, s) - 0.5).abs() < 1e-12, "{t:?}");
        // Absorbing.
        let f = &abs[i];
        let (t, v) = (tr(f, &n), [f.v[0], f.v[1]]);
        for (e, z) in [(n2, zp), (s, zs)] {
            assert!((dn(t, e) + z * dn(v, e)).abs() < 1e-9 * z, "incoming");
            assert!(((dn(t, e) - z * dn(v, e)) - (dn(t0, e) - z * dn(v2, e))).abs() < 1e-9 * z, "outgoing");
        }
    }
    // A velocity condition reaches only the particles whose nearest surface is the part's; a
    // surface component is refused on a face of the box.
    let mut bad = Boundary::<f64>::new();
    bad.push(Condition::new(Face::low(0), Component::SurfaceSlip, TimeFunction::Constant(0.0))).unwrap();
    assert!(bad.validate::<2>().is_err());
    let mut bad = Boundary::<f64>::new();
    bad.push(Condition::on_surface(part, Component::SurfaceShear, TimeFunction::Constant(1.0))).unwrap();
    assert!(bad.validate::<3>().is_err());
}
