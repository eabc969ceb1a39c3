//! Boundary conditions on real particles: prescribed velocity or stress components on the faces of
//! the lattice, or on part of a face, with time functions (section 4); and the characteristic
//! (absorbing) condition of a non-reflecting face.
//!
//! A condition overwrites one component on every real particle of its face (within its
//! [`Condition::range`]), after every update of the real particles (with its value at `t^{n+1}`)
//! and on their own values at `t^{n+1/2}` used by the difference gradient (with its mean over the
//! step, see [`TimeFunction::mean`]). Conditions apply in the order they were added, so where two
//! set the same component on a shared edge or corner, the last one wins.
//!
//! An absorbing condition ([`Component::Absorbing`]) does not overwrite a component with data: it
//! keeps the outgoing characteristic of the particle's own state and sets the incoming one to zero,
//! so that the traction and velocity satisfy `t_b = -Z v_b` (`Z = rho c_p` for the normal pair,
//! `rho c_s` for a shear pair). See [`Boundary::absorbing`].

mod condition;
mod time;

pub use crate::state::stress_index;
pub use condition::{Boundary, Component, Condition, ALL_PARTS, MAX_CONDITIONS};
pub use time::{jump_tolerance, TimeFunction, TABLE_POINTS};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::lattice::{Face, Lattice};
    use crate::state::Fields;
    use crate::Real;

    /// A pulse of `duration = k dt` lasts exactly `k` steps when `t = n dt` is computed in the
    /// scalar type, in `f32` as in `f64` (the convention of [`TimeFunction::Pulse`]): `at` is the
    /// value for `n < k`, `before` for `n <= k`, and the limited scheme's half-step datum is the
    /// whole value for the steps `n < k`, zero after. Expected: the definition of the pulse.
    #[test]
    fn a_pulse_of_whole_steps_lasts_them_in_both_precisions() {
        fn check<T: Real>(dt: f64, k: u32) {
            let dt_t = T::of(dt);
            let f = TimeFunction::Pulse { value: T::ONE, duration: T::of(k as f64 * dt) };
            for n in 0..(2 * k) {
                let (t0, t1) = (T::of(n as f64) * dt_t, T::of((n + 1) as f64) * dt_t);
                assert_eq!(f.at(t0) == T::ONE, n < k, "at, step {n} of {k}, dt {dt}");
                assert_eq!(f.before(t0) == T::ONE, n <= k, "before, step {n} of {k}, dt {dt}");
                let m = f.inner_mean(t0, t1);
                assert_eq!(m.f64(), if n < k { 1.0 } else { 0.0 }, "inner mean, step {n} of {k}, dt {dt}");
            }
        }
        for (dt, k) in [(4e-5, 50), (5e-5, 20), (1e-4, 30), (2.5e-5, 160), (3.3e-5, 77)] {
            check::<f64>(dt, k);
            check::<f32>(dt, k);
        }
    }

    /// Expected values from the definition: the pulse is 2 on [0, 1), 0 after.
    #[test]
    fn pulse_values_and_means() {
        let p = TimeFunction::Pulse { value: 2.0_f64, duration: 1.0 };
        assert_eq!(p.at(0.0), 2.0);
        assert_eq!(p.at(0.999), 2.0);
        assert_eq!(p.at(1.0), 0.0); // right-continuous
        assert_eq!(p.at(1.0 - 1e-12), 0.0); // round-off below the jump counts as at it
        assert_eq!(p.mean(0.2, 0.8), 2.0);
        assert_eq!(p.mean(0.5, 1.0 + 1e-13), 2.0); // step ending on the jump: fully on
        assert_eq!(p.mean(1.0 - 1e-13, 1.5), 0.0); // step starting on the jump: fully off
        assert!((p.mean(0.75, 1.25) - 1.0).abs() < 1e-15); // half on
        assert_eq!(TimeFunction::Constant(3.0_f64).mean(0.0, 5.0), 3.0);
    }

    /// Particle by particle (the fused step) and over the whole set (the definition) the boundary
    /// data give the same bits: every face and corner of a 2D lattice, with two conditions on the
    /// same component of a corner (the later one wins either way).
    #[test]
    fn per_particle_data_equal_the_whole_set() {
        let lat = Lattice::<f64, 2>::new([5, 4], [1.0, 0.5]).unwrap();
        let mut b = Boundary::new();
        b.symmetry(Face::low(0), 2).unwrap();
        b.traction_free(Face::high(0), 2).unwrap();
        b.velocity(Face::high(1), 1, TimeFunction::Pulse { value: -2.0, duration: 1.0 }).unwrap();
        b.stress(Face::low(1), 3, TimeFunction::Constant(7.0)).unwrap();
        b.velocity(Face::low(1), 0, TimeFunction::Constant(0.25)).unwrap();
        let n = lat.len(crate::Set::Real);
        let mut whole = [Fields::<f64>::ZERO; 20];
        for (i, f) in whole.iter_mut().enumerate() {
            f.s = [1.0 + i as f64, 2.0, 3.0, 4.0, 5.0, 6.0];
            f.v = [0.5 * i as f64, -1.0, 9.0];
        }
        let mut each = whole;
        b.apply(&lat, 0.5, &mut whole[..n]);
        let values = b.values(|f| f.at(0.5));
        for (i, f) in each.iter_mut().enumerate().take(n) {
            b.apply_faces(b.mask_of(&lat, i), &values, f, &lat, i);
        }
        assert_eq!(whole, each);
        // And the data did act: the corner (0, 0) has the later xy condition, the last low-y one.
        assert_eq!(each[0].s[3], 7.0);
        assert_eq!(each[0].v[0], 0.25);
        assert_eq!(each[n - 1].v[1], -2.0);
    }

    /// Expected: each shape's definition at chosen points, and its step mean equal to a fine
    /// midpoint-rule integral of the point values (the mean is the exact integral over the step;
    /// the midpoint rule is within 1e-4 here, the pulse's jump included).
    #[test]
    fn shapes_values_and_means() {
        let mut t = [0.0; TABLE_POINTS];
        let mut v = [0.0; TABLE_POINTS];
        t[..3].copy_from_slice(&[1.0, 2.0, 4.0]);
        v[..3].copy_from_slice(&[0.0, 2.0, -2.0]);
        let table = TimeFunction::Table { len: 3, t, value: v };
        assert_eq!(table.at(0.5), 0.0);
        assert_eq!(table.at(1.5), 1.0);
        assert_eq!(table.at(3.0), 0.0);
        assert_eq!(table.at(9.0), -2.0);
        let ramp = TimeFunction::Ramp { value: 4.0, rise: 2.0 };
        assert_eq!(ramp.at(1.0), 2.0);
        assert_eq!(ramp.at(3.0), 4.0);
        let ricker = TimeFunction::Ricker { amplitude: 3.0_f64, frequency: 10.0, delay: 0.1 };
        assert!((ricker.at(0.1) - 3.0).abs() < 1e-15);
        // Zeros of (1 - 2 a): a = 1/2, tau = 1 / (pi f sqrt 2).
        let tz = 0.1 + 1.0 / (core::f64::consts::PI * 10.0 * 2f64.sqrt());
        assert!(ricker.at(tz).abs() < 1e-12);
        let sine = TimeFunction::Sine { amplitude: 2.0_f64, frequency: 5.0, cycles: 1.5 };
        assert!((sine.at(0.05) - 2.0).abs() < 1e-12);
        assert_eq!(sine.at(0.31), 0.0);
        for f in [table, ramp, ricker, sine, TimeFunction::Pulse { value: 2.0, duration: 0.25 }] {
            for &(a, b) in &[(0.0, 0.3), (0.7, 1.9), (1.2, 3.3), (0.05, 0.12), (3.9, 4.6)] {
                let n = 20000;
                let h = (b - a) / n as f64;
                let num: f64 = (0..n).map(|k| f.at(a + (k as f64 + 0.5) * h)).sum::<f64>() / n as f64;
                assert!((f.mean(a, b) - num).abs() < 1e-4, "{f:?} on [{a}, {b}]: {} vs {num}", f.mean(a, b));
            }
        }
        assert!(TimeFunction::Ricker { amplitude: 1.0, frequency: 0.0, delay: 0.0 }.validate().is_err());
        let mut bad = t;
        bad[2] = 1.5;
        assert!(TimeFunction::Table { len: 3, t: bad, value: v }.validate().is_err());
    }

    /// Expected: a condition with a range reaches exactly the face particles inside it (ends
    /// included), and a fill condition only the face particles no other condition of its face
    /// reaches.
    #[test]
    fn ranges_and_fill() {
        let lat = Lattice::<f64, 2>::new([5, 3], [1.0, 0.5]).unwrap();
        let mut b = Boundary::new();
        let mut fill = Condition::new(Face::high(1), Component::Stress(1), TimeFunction::Constant(0.0));
        fill.fill = true;
        b.push(fill).unwrap();
        let mut load = Condition::new(Face::high(1), Component::Stress(1), TimeFunction::Constant(-1.0));
        load.range[0] = [0.0, 0.5];
        b.push(load).unwrap();
        // Top row: particles 10..15 at x = 0, 0.25, 0.5, 0.75, 1.
        let masks: heapless::Vec<u32, 5> = (10..15).map(|i| b.mask_of(&lat, i)).collect();
        assert_eq!(&masks[..], &[2, 2, 2, 1, 1]);
        assert_eq!(b.mask_of(&lat, 7), 0);
        let mut bad = Condition::new(Face::high(1), Component::Stress(1), TimeFunction::Constant(0.0));
        bad.range[0] = [0.6, 0.2];
        assert!(b.push(bad).is_err());
    }

    /// Expected: the absorbing projection keeps the outgoing characteristic `t - Z v` and makes
    /// the incoming one `t + Z v` zero; a state that is already a pure outgoing wave is unchanged.
    #[test]
    fn absorbing_projection() {
        let lat = Lattice::<f64, 1>::new([3], [1.0]).unwrap();
        let m = crate::Material { density: 2.0, young: 8.0, poisson: 0.0, model: crate::Model::Elastic };
        let z = 2.0 * 2.0; // rho c, c = sqrt(8 / 2) = 2
        let mut b = Boundary::new();
        b.absorbing(Face::high(0), 1, &m).unwrap();
        b.absorbing(Face::low(0), 1, &m).unwrap();
        let mut f = [Fields::<f64>::ZERO; 3];
        // Right end: a right-going wave has sigma = -Z v: unchanged.
        f[2].v[0] = 0.5;
        f[2].s[0] = -z * 0.5;
        // Left end: any state; afterwards sigma = +Z v (left-going), t - Z v kept (t = -sigma).
        f[0].v[0] = 0.3;
        f[0].s[0] = 0.7;
        let w = -0.7 - z * 0.3;
        b.apply(&lat, 0.0, &mut f);
        assert_eq!(f[2].v[0], 0.5);
        assert_eq!(f[2].s[0], -z * 0.5);
        assert!((f[0].s[0] - z * f[0].v[0]).abs() < 1e-15);
        assert!((-f[0].s[0] - z * f[0].v[0] - w).abs() < 1e-15);
    }
}
