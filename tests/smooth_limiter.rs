//! `Limiter::Smooth`'s choice at one interface (`tsph::limiter::smooth_limited`), on data whose
//! answer is known: samples of a sinusoid are smooth everywhere (the unlimited value is kept,
//! peaks included), a jump is limited as `monotone` limits it.

use crate::common;

use common::{big_stack, bits, Reversed};
use tsph::limiter::{courant_superbee, smooth_limited, Courant, PSI0};
use tsph::{cases, Kernel, Limiter, Material, Model, Perzyna, Solver, Workspace};

/// The five differences around interface `i + 1/2` of `w_j = sin(2 pi j / n + phase)`.
fn sine(n: f64, phase: f64, i: i32) -> [f64; 5] {
    let w = |j: i32| (2.0 * std::f64::consts::PI * j as f64 / n + phase).sin();
    [-2, -1, 0, 1, 2].map(|o| w(i + o + 1) - w(i + o))
}

/// The third-order value of the scheme at Courant number `nu` (the Sweby-form flux limiter
/// `phi(r) = (2 - nu) / 3 + (1 + nu) / 3 r`: Lax-Wendroff plus a third of the Warming-Beam
/// correction, the one-parameter member that is exact for cubic data; Leonard's QUICKEST / the
/// Warming-Kutler-Lomax third-order scheme), computed here from its textbook form.
fn third(d: [f64; 5], nu: f64) -> f64 {
    ((2.0 - nu) * d[2] + (1.0 + nu) * d[1]) / 3.0
}

/// On a sinusoid of `n` samples per wavelength the jump ratio is at most
/// `1 / (2 cos(2 pi / n)) < PSI0` (`n >= 12`): no interface is a jump core. Where the upwind
/// and own differences have one sign and `phi` stays within Sweby's `min(2 r, 2)` the value is
/// the third-order one; next to the peaks (differences of opposite signs, where a TVD limiter
/// returns zero, or a third-order value outside that region) the second differences `-4 sin^2(pi / n) w_j` have one sign and, for
/// `n >= 20`, are within `CURVATURE_RATIO` of each other: the unlimited difference is kept.
#[test]
fn a_sinusoid_is_left_unclipped() {
    assert!(1.0 / (2.0 * (2.0 * std::f64::consts::PI / 12.0).cos()) < PSI0);
    for nu in [0.2, 0.5, 0.9] {
        let c = Courant::new(nu);
        for n in [20.0, 40.0, 80.0] {
            for phase in [0.0, 0.1, 0.37, 1.0] {
                let mut peaks = 0;
                for i in 0..n as i32 {
                    let d = sine(n, phase, i);
                    let got = smooth_limited(Limiter::Superbee, d, &c);
                    let want = third(d, nu);
                    if d[1] * d[2] > 0.0 && want.abs() <= 2.0 * d[1].abs().min(d[2].abs()) {
                        assert!((got - want).abs() <= 1e-15 * d[2].abs(), "nu {nu} n {n} phase {phase} i {i}: {got} {want}");
                    } else {
                        peaks += 1;
                        assert_eq!(got, d[2], "peak: nu {nu} n {n} phase {phase} i {i}: {d:?}");
                    }
                    if d[1] * d[2] <= 0.0 {
                        // where the TVD limiter it replaces clips it
                        assert_eq!(Limiter::Superbee.limited(d[1], d[2]), 0.0);
                    }
                }
                assert!(peaks >= 2, "n {n} phase {phase}");
            }
        }
    }
}

/// A jump (`Delta_I = 1`, its neighbours 0) and the interfaces next to it are limited by the TVD
/// limiter: MC as `Limiter::Mc.limited`, superbee in its Courant-number form, which lies in
/// Sweby's Courant-number-dependent TVD region (`0 <= phi <= 2 r / nu`, `phi <= 2 / (1 - nu)`;
/// Sweby 1984), is 1 at `r = 1` (second order) and takes the larger of its two bounds'
/// superbee-like branches: `max(min(2 r / nu, 1), min(r, 2 / (1 - nu)))`.
#[test]
fn a_jump_is_limited_by_the_tvd_limiter() {
    let jump = [0.0, 0.0, 1.0, 0.0, 0.0];
    for nu in [0.15, 0.5, 0.99] {
        let c = Courant::new(nu);
        for lim in [Limiter::Superbee, Limiter::Mc] {
            for shift in 0..3 {
                // The jump at Delta_{I-1}, Delta_I or Delta_{I+1}.
                let mut d = [0.0; 5];
                d[1 + shift] = 1.0;
                d[2] += 0.25; // a smeared front: the own difference is not zero
                let want = if lim == Limiter::Mc { Limiter::Mc.limited(d[1], d[2]) } else { courant_superbee(d[1], d[2], &c) };
                assert_eq!(smooth_limited(lim, d, &c), want, "{lim:?} {d:?}");
            }
            assert_eq!(smooth_limited(lim, jump, &c), 0.0);
        }
        for r in [-1.0, 0.0, 0.1, 0.3, 0.5, 1.0, 1.5, 2.0, 3.0, 10.0, 300.0] {
            let phi = courant_superbee(r, 1.0, &c);
            let textbook = f64::max(0.0, f64::max(f64::min(2.0 * r / nu, 1.0), f64::min(r, 2.0 / (1.0 - nu))));
            assert!((phi - textbook).abs() <= 1e-13 * textbook.max(1.0), "nu {nu} r {r}: {phi} {textbook}");
            assert!(phi >= 0.0 && phi <= f64::max(0.0, 2.0 * r / nu) * (1.0 + 1e-15) && phi * (1.0 - nu) <= 2.0 * (1.0 + 1e-15), "nu {nu} r {r}: {phi}");
            // -b gives -phi b (odd in the pair)
            assert_eq!(courant_superbee(-r, -1.0, &c), -phi);
        }
        assert_eq!(courant_superbee(1.0, 1.0, &c), 1.0);
    }
}

/// `smooth` reads the differences of virtual particles two spacings away: lane groups off, and a
/// chunked executor run backwards (chunks of 37 particles, so neighbours across chunk ends), give
/// the serial lane path's bits, on the shear-band specimen (plastic sources) and the bar.
#[test]
fn smooth_step_is_the_same_with_lanes_and_chunks() {
    big_stack(|| {
        let perzyna = Material {
            density: 2000.0,
            young: 8e7,
            poisson: 0.3,
            model: Model::Perzyna(Perzyna { yield_stress: 5e5, hardening: -8e6, fluidity: 25.0, exponent: 1.0, residual_yield: 1e5 }),
        };
        let elastic = Material { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic };
        let spec = || {
            let mut p = cases::specimen(0.5, 1.0, 21, 41, perzyna, 1.0, 10e-3, 2e-5, Kernel::default()).unwrap();
            p.limiter = Limiter::Smooth;
            p
        };
        let bar = || {
            let mut p = cases::bar(1.0, 100, elastic, 1.0, 2.5e-3, 3e-5, Kernel::default()).unwrap();
            p.limiter = Limiter::Smooth;
            p
        };
        let mut w = [(); 3].map(|_| Workspace::<f64, 2, 2048, 16384>::boxed());
        let [wa, wb, wc] = &mut w;
        let (mut a, mut b, mut c) = (Solver::new(spec(), wa).unwrap(), Solver::new(spec(), wb).unwrap(), Solver::new(spec(), wc).unwrap());
        b.set_lane_groups(false);
        for _ in 0..400 {
            a.step().unwrap();
            b.step().unwrap();
            c.step_with(&Reversed(37)).unwrap();
        }
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(bits(&a), bits(&c));
        let mut w = [(); 3].map(|_| Workspace::<f64, 1, 2048, 16384>::boxed());
        let [wa, wb, wc] = &mut w;
        let (mut a, mut b, mut c) = (Solver::new(bar(), wa).unwrap(), Solver::new(bar(), wb).unwrap(), Solver::new(bar(), wc).unwrap());
        b.set_lane_groups(false);
        for _ in 0..300 {
            a.step().unwrap();
            b.step().unwrap();
            c.step_with(&Reversed(37)).unwrap();
        }
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(bits(&a), bits(&c));
    });
}
