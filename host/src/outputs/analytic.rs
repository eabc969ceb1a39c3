//! Analytical solutions of the 1D bar (section 4.1), used as references for the plots and the
//! error figures in `summary.json`.
//!
//! Sign convention: tension positive. The bar `0 <= x <= L` is pushed at `x = 0` with
//! `v(0,t) = v0` for `t <= tf`, then held (`v = 0`); `x = L` is fixed. A push with `v0 > 0` sends
//! a compressive wave: `sigma < 0`.

/// Elastic bar: the exact solution by d'Alembert, with every reflection at both ends (method of
/// images). `c = sqrt(E/rho)`, impedance `Z = rho c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticBar {
    /// Length [m].
    pub length: f64,
    /// Density [kg/m^3].
    pub density: f64,
    /// Young's modulus [Pa].
    pub young: f64,
    /// Imposed velocity [m/s].
    pub v0: f64,
    /// Pulse duration [s].
    pub duration: f64,
}

impl ElasticBar {
    /// Wave speed [m/s].
    pub fn c(&self) -> f64 {
        (self.young / self.density).sqrt()
    }

    fn g(&self, tau: f64) -> f64 {
        if tau >= 0.0 && tau < self.duration {
            self.v0
        } else {
            0.0
        }
    }

    /// Sums `f(right-going image, left-going image)` over all images that have started at `t`.
    fn images(&self, x: f64, t: f64, sign: f64) -> f64 {
        let (c, l) = (self.c(), self.length);
        let mut s = 0.0;
        let mut k = 0.0;
        loop {
            let a = t - (2.0 * k * l + x) / c;
            if a < 0.0 {
                break;
            }
            s += self.g(a) + sign * self.g(t - (2.0 * (k + 1.0) * l - x) / c);
            k += 1.0;
        }
        s
    }

    /// Velocity `v(x, t)` [m/s].
    pub fn velocity(&self, x: f64, t: f64) -> f64 {
        self.images(x, t, -1.0)
    }

    /// Stress `sigma(x, t)` [Pa], tension positive.
    pub fn stress(&self, x: f64, t: f64) -> f64 {
        -self.density * self.c() * self.images(x, t, 1.0)
    }
}

/// Eq. 38: stress at the fixed end of a Perzyna bar with `N = 0`,
/// `|sigma(L,t)| = 2 v0 sqrt(rho E) - E gamma (t - t0) / 2` for `t0 < t < t0 + tf`, else 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerzynaN0Wall {
    /// The elastic bar it is built on.
    pub bar: ElasticBar,
    /// Fluidity gamma [1/s].
    pub fluidity: f64,
}

impl PerzynaN0Wall {
    /// Eq. 38 holds when the incident wave is elastic (`Z v0 <= sigma0`), the reflected one is
    /// viscoplastic (`2 Z v0 > sigma0`) and stays so over the whole pulse at the wall
    /// (`2 Z v0 - E gamma tf / 2 > sigma0 + H gamma tf`, and `F0 > 0`), and the pulse has left
    /// `x = 0` before the reflected wave returns (`tf <= 2 t0`) (docs/method.md, "Conventions"). Returns
    /// the model and the end of its time window, `3 t0` (when the first re-reflection arrives).
    pub fn new(bar: ElasticBar, yield_stress: f64, hardening: f64, fluidity: f64) -> Option<(Self, f64)> {
        let z = bar.density * bar.c();
        let t0 = bar.length / bar.c();
        let tf = bar.duration;
        let v0 = bar.v0.abs();
        let sustained = 2.0 * z * v0 - 0.5 * bar.young * fluidity * tf
            > yield_stress + hardening * fluidity * tf;
        let ok = z * v0 <= yield_stress
            && 2.0 * z * v0 > yield_stress
            && sustained
            && yield_stress + hardening * fluidity * tf > 0.0
            && tf <= 2.0 * t0;
        ok.then_some((PerzynaN0Wall { bar, fluidity }, 3.0 * t0))
    }

    /// Stress at `x = L` [Pa], tension positive.
    pub fn stress(&self, t: f64) -> f64 {
        let b = &self.bar;
        let t0 = b.length / b.c();
        let tr = t0 + b.duration;
        if t > t0 && t < tr {
            let z = b.density * b.c();
            let mag = 2.0 * b.v0.abs() * z - 0.5 * b.young * self.fluidity * (t - t0);
            -b.v0.signum() * mag
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> ElasticBar {
        ElasticBar {
            length: 1.0,
            density: 2000.0,
            young: 8e7,
            v0: 1.0,
            duration: 2.5e-3,
        }
    }

    /// The paper's numbers (section 4.1.1): c = 200 m/s, incident amplitude 4e5 Pa, doubled to
    /// 8e5 Pa at the fixed end; v(0.5) = +1 then -1 m/s after reflection.
    #[test]
    fn paper_values() {
        let b = paper();
        assert_eq!(b.c(), 200.0);
        assert_eq!(b.stress(0.5, 3e-3), -4e5);
        assert_eq!(b.stress(1.0, 6e-3), -8e5);
        assert_eq!(b.stress(1.0, 8e-3), 0.0);
        assert_eq!(b.velocity(0.5, 3e-3), 1.0);
        assert_eq!(b.velocity(0.5, 6e-3), 0.0);
        assert_eq!(b.velocity(0.5, 8e-3), -1.0);
        assert_eq!(b.velocity(1.0, 6e-3), 0.0);
        // The boundary conditions hold for all t.
        for k in 0..300 {
            let t = k as f64 * 1e-4;
            assert_eq!(b.velocity(0.0, t), if t < 2.5e-3 { 1.0 } else { 0.0 });
            assert_eq!(b.velocity(1.0, t), 0.0);
        }
    }

    /// Eq. 38 with the paper's values: 8e5 at t0 = 5 ms falling at E gamma / 2 = 4e7 Pa/s.
    #[test]
    fn eq38_paper_values() {
        let (w, end) = PerzynaN0Wall::new(paper(), 4e5, -8e6, 1.0).unwrap();
        assert_eq!(end, 15e-3);
        assert!((w.stress(6e-3) + (8e5 - 4e7 * 1e-3)).abs() < 1e-6);
        assert_eq!(w.stress(4e-3), 0.0);
        assert_eq!(w.stress(8e-3), 0.0);
        // Incident wave above yield: eq. 38 does not apply.
        assert!(PerzynaN0Wall::new(paper(), 3e5, -8e6, 1.0).is_none());
    }
}
