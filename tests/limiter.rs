//! The limited (monotone) half step, `tsph::Limiter`: exact where the paper's scheme is exact,
//! no new extrema at fronts, accurate at small Courant numbers, and the same bits with and
//! without lane groups and with a chunked executor. Expected values come from the exact
//! solutions of the 1D wave problems (d'Alembert, with reflections) and from the TVD conditions
//! of the limiter functions, not from this code's output.

use crate::common;

use common::{big_stack, bits, tsph_problem, Reversed};
use tsph::{cases, Boundary, Face, Kernel, Lattice, Limiter, Material, Method, Model, Perzyna, Problem, Solver, TimeFunction, Workspace};

const N: usize = 2048;
const E: usize = 16384;

fn elastic(poisson: f64) -> Material<f64> {
    Material { density: 2000.0, young: 8e7, poisson, model: Model::Elastic }
}

fn perzyna(exponent: f64) -> Material<f64> {
    Material {
        density: 2000.0,
        young: 8e7,
        poisson: 0.3,
        model: Model::Perzyna(Perzyna { yield_stress: 5e5, hardening: -8e6, fluidity: 25.0, exponent, residual_yield: 1e5 }),
    }
}

/// The laterally confined plane wave: the specimen's lattice, both x faces symmetric, bottom
/// fixed, top pushed down at `v0` for `duration`. Every particle moves vertically and the problem
/// is the 1D bar's with the P-wave modulus `M = E (1 - nu) / ((1 + nu)(1 - 2 nu))`.
fn plane_wave(nx: usize, ny: usize, courant: f64, limiter: Limiter) -> Problem<f64, 2> {
    let dy = 1.0 / (ny - 1) as f64;
    let dt = courant * dy / elastic(0.3).wave_speed(2);
    plane_wave_with(nx, ny, dt, pulse(dt), limiter)
}

fn plane_wave_with(nx: usize, ny: usize, dt: f64, duration: f64, limiter: Limiter) -> Problem<f64, 2> {
    let m = elastic(0.3);
    let mut b = Boundary::new();
    b.symmetry(Face::low(0), 2).unwrap();
    b.symmetry(Face::high(0), 2).unwrap();
    b.velocity(Face::high(1), 1, TimeFunction::Pulse { value: -1.0, duration }).unwrap();
    b.stress(Face::high(1), 3, TimeFunction::Constant(0.0)).unwrap();
    b.fixed(Face::low(1), 2).unwrap();
    tsph_problem(Lattice::new([nx, ny], [0.5, 1.0]).unwrap(), m, b, dt, limiter)
}

/// The pulse of about 2 ms, a whole number of steps `dt` long, so that the front's error is
/// measured alone: a pulse ending inside a step ends, in the limited scheme, at the middle of that
/// step (`TimeFunction::inner_mean`), which adds up to half a step of pulse length to the L1
/// error (tested on the bar below).
fn pulse(dt: f64) -> f64 {
    (2e-3 / dt).round() * dt
}

/// Relative L1 error, overshoot and undershoot (beyond the exact solution's range, relative to
/// its peak) of samples `(t, y)` against a piecewise-constant `exact(t)`; a sample on a jump is
/// compared with the mean of the two sides.
fn errors(samples: &[(f64, f64)], exact: impl Fn(f64) -> f64) -> (f64, f64, f64) {
    let at = |t: f64| 0.5 * (exact(t - 1e-12) + exact(t + 1e-12));
    let (mut num, mut den, mut lo, mut hi, mut ymin, mut ymax) = (0.0, 0.0, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for &(t, y) in samples {
        let r = at(t);
        num += (y - r).abs();
        den += r.abs();
        lo = lo.min(r);
        hi = hi.max(r);
        ymin = ymin.min(y);
        ymax = ymax.max(y);
    }
    let peak = lo.abs().max(hi.abs());
    (num / den, (lo - ymin).max(0.0) / peak, (ymax - hi).max(0.0) / peak)
}

/// Bottom stress `syy` at the bottom centre of the plane wave up to `end`.
fn plane_wave_history(nx: usize, ny: usize, courant: f64, limiter: Limiter, end: f64) -> Vec<(f64, f64)> {
    history_of(plane_wave(nx, ny, courant, limiter), end)
}

fn history_of(p: Problem<f64, 2>, end: f64) -> Vec<(f64, f64)> {
    let nx = p.lattice.counts()[0];
    let probe = p.lattice.linear_index(tsph::Set::Real, &[nx / 2, 0]);
    let mut ws = Workspace::<f64, 2, N, E>::boxed();
    let mut s = Solver::new(p, &mut ws).unwrap();
    let mut h = Vec::new();
    while s.time() < end - 1e-12 {
        let r = s.step().unwrap();
        h.push((r.time, s.real().get(probe).unwrap().s[1]));
    }
    h
}

/// The exact bottom stress of the plane wave: the compressive pulse `rho c_p v0` doubled by the
/// fixed bottom, from `H / c_p` for the pulse's duration (the next arrival is at `3 H / c_p`).
fn plane_wave_exact(t: f64, duration: f64) -> f64 {
    let m = elastic(0.3);
    let cp = m.wave_speed(2);
    let arrive = 1.0 / cp;
    if t > arrive && t < arrive + duration {
        -2.0 * m.density * cp * 1.0
    } else {
        0.0
    }
}

#[test]
fn plane_wave_2d_is_monotone_and_accurate() {
    big_stack(|| {
        // The paper's 2D time step is P-wave Courant number 0.37; 0.99 is near the exact case.
        // Bounds: the acceptance figures of the shock-capturing issue (L1 <= 0.10 at C = 0.37,
        // <= 0.06 at 0.99, no new extremum beyond 1 % of the peak).
        for (courant, l1_max) in [(0.37, 0.10), (0.99, 0.06)] {
            let d = pulse(courant * (1.0 / 40.0) / elastic(0.3).wave_speed(2));
            let exact = |t| plane_wave_exact(t, d);
            let h = plane_wave_history(21, 41, courant, Limiter::MONOTONE, 10e-3);
            let (l1, over, under) = errors(&h, exact);
            assert!(l1 <= l1_max, "C = {courant}: L1 {l1}");
            assert!(over <= 0.01 && under <= 0.01, "C = {courant}: overshoot {over}, undershoot {under}");
            // The paper's scheme rings here: the limiter is what removes it.
            let (_, over_none, under_none) = errors(&plane_wave_history(21, 41, courant, Limiter::None, 10e-3), exact);
            assert!(over_none.max(under_none) > 0.02, "C = {courant}: {over_none} {under_none}");
        }
    });
}

/// The shipped `plane_wave_2d.toml` at C = 0.99: its 2 ms pulse is not a whole number of steps
/// (it ends 3/4 into step 19), so the limited scheme's boundary datum shortens it by up to half a
/// step; the acceptance bound is the (L1 <= 0.06, no extremum beyond 1 %) all the same.
/// The front error alone is what the 1D bar with the same lattice spacing and Courant number has:
/// the symmetry faces mirror their supports, so the 2D scheme must reduce to the 1D one.
#[test]
fn shipped_plane_wave_at_courant_099() {
    big_stack(|| {
        let m = elastic(0.3);
        let dt = 0.99 * (1.0 / 40.0) / m.wave_speed(2);
        let h = history_of(plane_wave_with(21, 41, dt, 2e-3, Limiter::MONOTONE), 10e-3);
        let (l1, over, under) = errors(&h, |t| plane_wave_exact(t, 2e-3));
        assert!(l1 <= 0.06, "L1 {l1}");
        assert!(over <= 0.01 && under <= 0.01, "overshoot {over}, undershoot {under}");
    });
}

/// A plane wave between two symmetry faces is uniform across them in the exact solution, and the
/// mirrored supports keep it so: every row of the lattice holds one value per field to round-off
/// (the velocity across the faces stays zero), at both Courant numbers and for every limiter; and
/// its bottom stress is the 1D bar's with the P-wave modulus, step for step, to round-off (the 1D
/// operators are the 2D ones restricted to fields uniform along x). The paper's scheme (no
/// limiter) keeps its grown supports, which is what breaks the uniformity.
#[test]
fn plane_wave_between_symmetry_faces_stays_plane() {
    big_stack(|| {
        let m = elastic(0.3);
        for courant in [0.37, 0.99] {
            let dt = courant * (1.0 / 40.0) / m.wave_speed(2);
            for limiter in [Limiter::MONOTONE, Limiter::Minmod, Limiter::Superbee] {
                let p = plane_wave_with(21, 41, dt, 2e-3, limiter);
                let lat = p.lattice;
                let mut ws = Workspace::<f64, 2, N, E>::boxed();
                let mut s = Solver::new(p, &mut ws).unwrap();
                // The 1D bar: length 1 (the height), 41 particles, P-wave modulus, same pulse.
                let pw = Material { young: m.density * m.wave_speed(2).powi(2), poisson: 0.0, ..m };
                let mut bar = cases::bar(1.0, 41, pw, 1.0, 2e-3, dt, Kernel::default()).unwrap();
                bar.limiter = limiter;
                let mut wb = Workspace::<f64, 1, N, E>::boxed();
                let mut b = Solver::new(bar, &mut wb).unwrap();
                let peak = 2.0 * m.density * m.wave_speed(2);
                let mut worst_row = 0.0f64;
                let mut worst_bar = 0.0f64;
                while s.time() < 6e-3 {
                    s.step().unwrap();
                    b.step().unwrap();
                    for row in 0..41 {
                        let f0 = s.real().get(lat.linear_index(tsph::Set::Real, &[0, row])).unwrap();
                        for col in 1..21 {
                            let f = s.real().get(lat.linear_index(tsph::Set::Real, &[col, row])).unwrap();
                            worst_row = worst_row.max((f.s[1] - f0.s[1]).abs() / peak).max((f.s[0] - f0.s[0]).abs() / peak);
                            worst_row = worst_row.max((f.v[1] - f0.v[1]).abs()).max(f.v[0].abs());
                        }
                        // Row `row` of the 2D lattice (y up, pushed at the top) is bar particle
                        // `40 - row` (x from the pushed end).
                        let fb = b.real().get(40 - row).unwrap();
                        worst_bar = worst_bar.max((f0.s[1] - fb.s[0]).abs() / peak).max((-f0.v[1] - fb.v[0]).abs());
                    }
                }
                assert!(worst_row < 1e-12, "C = {courant}, {limiter:?}: rows differ by {worst_row}");
                assert!(worst_bar < 1e-9, "C = {courant}, {limiter:?}: 2D differs from 1D by {worst_bar}");
            }
        }
        // The grown supports of the paper's construction (`SymmetryPlanes::Grow`) do not keep the
        // wave plane: the rows differ by about 1 % of the peak within 1 ms.
        let dt = 0.99 * (1.0 / 40.0) / m.wave_speed(2);
        let mut p = plane_wave_with(21, 41, dt, 2e-3, Limiter::MONOTONE);
        p.kernel.symmetry = tsph::SymmetryPlanes::Grow;
        let lat = p.lattice;
        let mut ws = Workspace::<f64, 2, N, E>::boxed();
        let mut s = Solver::new(p, &mut ws).unwrap();
        while s.time() < 1e-3 {
            s.step().unwrap();
        }
        let peak = 2.0 * m.density * m.wave_speed(2);
        let spread = (0..41)
            .map(|row| {
                let col = |c: usize| s.real().get(lat.linear_index(tsph::Set::Real, &[c, row])).unwrap().s[1];
                (1..21).map(|c| (col(c) - col(0)).abs() / peak).fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        assert!(spread > 1e-3, "grown supports: rows differ by {spread} only");
    });
}

/// The exact wall stress of the paper's bar (`L = 1`, `c = 200 m/s`, pushed at 1 m/s for
/// 2.5 ms, fixed at `x = L`): `-2 rho c v0` from `L / c` for the pulse's duration.
fn bar_exact(t: f64) -> f64 {
    if t > 5e-3 && t < 7.5e-3 {
        -2.0 * 2000.0 * 200.0
    } else {
        0.0
    }
}

fn bar_history(particles: usize, dt: f64, limiter: Limiter, material: Material<f64>) -> Vec<(f64, f64)> {
    let mut p = cases::bar(1.0, particles, material, 1.0, 2.5e-3, dt, Kernel::default()).unwrap();
    p.limiter = limiter;
    let mut ws = Workspace::<f64, 1, N, E>::boxed();
    let mut s = Solver::new(p, &mut ws).unwrap();
    let mut h = Vec::new();
    while s.time() < 12e-3 - 1e-12 {
        let r = s.step().unwrap();
        h.push((r.time, s.real().get(particles - 1).unwrap().s[0]));
    }
    h
}

#[test]
fn bar_at_courant_one_is_still_exact() {
    big_stack(|| {
        // At c dt = dx every limited correction carries the factor 1 - c dt / dx = 0: the pulse is
        // transported exactly (to round-off), as by the paper's scheme.
        let dt = (1.0 / 99.0) / 200.0;
        let h = bar_history(100, dt, Limiter::MONOTONE, elastic(0.0));
        let (l1, over, under) = errors(&h, bar_exact);
        assert!(l1 < 1e-9 && over < 1e-9 && under < 1e-9, "{l1} {over} {under}");
    });
}

#[test]
fn bar_is_monotone_at_every_courant_number() {
    big_stack(|| {
        // Bounds: the acceptance figures of the shock-capturing issue on the paper's 100-particle
        // bar against the exact solution.
        for courant in [0.1, 0.2, 0.37, 0.5, 0.75, 0.9, 0.99] {
            let h = bar_history(100, courant * (1.0 / 99.0) / 200.0, Limiter::MONOTONE, elastic(0.0));
            let (l1, over, under) = errors(&h, bar_exact);
            let l1_max = if courant >= 0.99 { 0.025 } else if courant >= 0.5 { 0.04 } else if courant >= 0.2 { 0.06 } else { 0.1 };
            assert!(l1 <= l1_max, "C = {courant}: L1 {l1}");
            assert!(over <= 0.01 && under <= 0.01, "C = {courant}: {over} {under}");
        }
    });
}

/// Lattices and time steps where the pulse ends and the front arrives inside a step (41 and 150
/// particles): still no new extremum (the paper's scheme: 3.6 % and 11.5 % at 41 particles).
#[test]
fn bar_with_a_pulse_ending_inside_a_step_is_monotone() {
    big_stack(|| {
        for particles in [41, 150] {
            for courant in [0.3, 0.73, 0.99] {
                let dt = courant * (1.0 / (particles - 1) as f64) / 200.0;
                let steps = 2.5e-3 / dt;
                assert!((steps - steps.round()).abs() > 0.05, "{particles} {courant}: the pulse should end inside a step");
                let (_, over, under) = errors(&bar_history(particles, dt, Limiter::MONOTONE, elastic(0.0)), bar_exact);
                assert!(over <= 0.01 && under <= 0.01, "{particles} particles, C = {courant}: {over} {under}");
            }
        }
    });
}

#[test]
fn bar_refinement_converges_without_overshoot() {
    big_stack(|| {
        let mut last = f64::INFINITY;
        for particles in [100, 199, 397, 793] {
            let dt = 0.99 * (1.0 / (particles - 1) as f64) / 200.0;
            let (l1, over, under) = errors(&bar_history(particles, dt, Limiter::MONOTONE, elastic(0.0)), bar_exact);
            assert!(over <= 0.01 && under <= 0.01, "{particles}: {over} {under}");
            assert!(l1 < last, "{particles}: L1 {l1} after {last}");
            last = l1;
        }
    });
}

/// Sweby's TVD region for flux limiters: `0 <= phi(r) <= min(2 r, 2)` for `r > 0`, `phi = 0` for
/// `r <= 0`, and `phi(1) = 1` (second order where the solution is smooth).
#[test]
fn limiter_functions_lie_in_the_tvd_region() {
    for lim in [Limiter::Minmod, Limiter::VanLeer, Limiter::Mc, Limiter::Superbee, Limiter::Monotone] {
        for b in [-3.0, -1e-3, 1e-300, 0.5, 2.0] {
            assert_eq!(lim.limited(b, b), b, "{lim:?}: phi(1) = 1");
            for r in [-2.0f64, -0.5, 0.0, 0.1, 0.5, 0.9, 1.5, 3.0, 100.0] {
                let phi = lim.limited(r * b, b) / b;
                assert!(phi >= 0.0, "{lim:?} r = {r}: {phi}");
                assert!(phi <= (2.0 * r).max(0.0) * (1.0 + 1e-15) && phi <= 2.0, "{lim:?} r = {r}: {phi}");
            }
        }
    }
    assert_eq!(Limiter::None.limited(-1.0, 2.0), 2.0);
}

/// Lane groups off, and a chunked executor run backwards, give the serial lane path's bits.
fn same_bits<const D: usize>(problem: impl Fn() -> Problem<f64, D>, steps: usize) {
    let mut w = [(); 3].map(|_| Workspace::<f64, D, N, E>::boxed());
    let [wa, wb, wc] = &mut w;
    let mut a = Solver::new(problem(), wa).unwrap();
    let mut b = Solver::new(problem(), wb).unwrap();
    let mut c = Solver::new(problem(), wc).unwrap();
    assert!(a.lane_targets()[0] > 0, "lane groups used");
    b.set_lane_groups(false);
    for n in 0..steps {
        let ra = a.step().unwrap();
        let rb = b.step().unwrap();
        let rc = c.step_with(&Reversed(37)).unwrap();
        assert_eq!(ra.max_speed.to_bits(), rb.max_speed.to_bits(), "step {n}");
        assert_eq!(ra.max_speed.to_bits(), rc.max_speed.to_bits(), "step {n}");
    }
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(bits(&a), bits(&c));
}

#[test]
fn limited_step_is_the_same_with_lanes_and_chunks() {
    big_stack(|| {
        for lim in [Limiter::MONOTONE, Limiter::Superbee, Limiter::VanLeer] {
            // The shear band (plastic sources, softening) and the bar.
            same_bits(
                || {
                    let mut p = cases::specimen(0.5, 1.0, 21, 41, perzyna(1.0), 1.0, 10e-3, 2e-5, Kernel::default()).unwrap();
                    p.limiter = lim;
                    p
                },
                400,
            );
            same_bits(
                || {
                    let mut p = cases::bar(1.0, 100, elastic(0.0), 1.0, 2.5e-3, 3e-5, Kernel::default()).unwrap();
                    p.limiter = lim;
                    p
                },
                300,
            );
        }
    });
}

#[test]
fn taylor_galerkin_in_2d_refuses_the_limiter() {
    let mut p = cases::specimen(0.5, 1.0, 21, 41, perzyna(1.0), 1.0, 10e-3, 1e-5, Kernel::default()).unwrap();
    p.limiter = Limiter::MONOTONE;
    p.method = Method::TaylorGalerkin { mass: tsph::Mass::Lumped, diagonal: tsph::Diagonal::Up };
    assert!(matches!(p.validate(), Err(tsph::Error::OutOfRange { name: "limiter", .. })));
}

#[test]
#[ignore]
fn print_plane_wave() {
    big_stack(|| {
        for lim in [Limiter::None, Limiter::Mc, Limiter::Superbee, Limiter::Monotone] {
            for c in [0.37, 0.9, 0.99] {
                let d = pulse(c * (1.0 / 40.0) / elastic(0.3).wave_speed(2));
                let (l1, o, u) = errors(&plane_wave_history(21, 41, c, lim, 10e-3), |t| plane_wave_exact(t, d));
                println!("{lim:?} C={c} L1={l1:.4} over={o:.4} under={u:.4}");
            }
        }
    });
}
