//! `Limiter::Smooth`'s choice at one interface (`tsph::limiter::smooth_limited`), on data whose
//! answer is known: samples of a sinusoid are smooth everywhere (the unlimited value is kept,
//! peaks included), a jump is limited as `monotone` limits it.

use crate::common;

use common::{big_stack, bits, Reversed};
use tsph::limiter::{smooth_limited, PSI0};
use tsph::{cases, Kernel, Limiter, Material, Model, Perzyna, Solver, Workspace};

/// The five differences around interface `i + 1/2` of `w_j = sin(2 pi j / n + phase)`.
fn sine(n: f64, phase: f64, i: i32) -> [f64; 5] {
    let w = |j: i32| (2.0 * std::f64::consts::PI * j as f64 / n + phase).sin();
    [-2, -1, 0, 1, 2].map(|o| w(i + o + 1) - w(i + o))
}

/// On a sinusoid of `n` samples per wavelength the jump ratio is at most
/// `1 / (2 cos(2 pi / n)) < PSI0` (`n >= 12`) and the second differences are
/// `-4 sin^2(pi / n) w_j`, of one sign near a peak and, for `n >= 20`, within `CURVATURE_RATIO`
/// of each other wherever Sweby's region would clip: every interface keeps the unlimited
/// difference, the peaks' too (where a TVD limiter returns zero). At `n = 12` the curvature test
/// fails next to the peaks and they are clipped (checked too).
#[test]
fn a_sinusoid_is_left_unlimited() {
    assert!(1.0 / (2.0 * (2.0 * std::f64::consts::PI / 12.0).cos()) < PSI0);
    let coarse = (0..12).filter(|&i| {
        let d = sine(12.0, 0.0, i);
        smooth_limited(Limiter::Superbee, d) != d[2]
    });
    assert!(coarse.count() > 0);
    for n in [20.0, 40.0, 80.0] {
        for phase in [0.0, 0.1, 0.37, 1.0] {
            for i in 0..n as i32 {
                let d = sine(n, phase, i);
                assert_eq!(smooth_limited(Limiter::Superbee, d), d[2], "n {n} phase {phase} i {i}: {d:?}");
            }
        }
        // The TVD limiter it replaces clips the peaks of the same data.
        let clipped = (0..n as i32).filter(|&i| {
            let d = sine(n, 0.1, i);
            Limiter::Superbee.limited(d[1], d[2]) != d[2]
        });
        assert!(clipped.count() > 0, "n {n}");
    }
}

/// A jump (`Delta_I = 1`, its neighbours 0) and the interfaces next to it are limited by `lim`:
/// the same values as `lim.limited` (the TVD function of the module docs).
#[test]
fn a_jump_is_limited_as_monotone_limits_it() {
    let jump = [0.0, 0.0, 1.0, 0.0, 0.0];
    for lim in [Limiter::Superbee, Limiter::Mc] {
        for shift in 0..3 {
            // The jump at Delta_{I-1}, Delta_I or Delta_{I+1}.
            let mut d = [0.0; 5];
            d[1 + shift] = 1.0;
            d[2] += 0.25; // a smeared front: the own difference is not zero
            assert_eq!(smooth_limited(lim, d), lim.limited(d[1], d[2]), "{lim:?} {d:?}");
        }
        assert_eq!(smooth_limited(lim, jump), 0.0);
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
