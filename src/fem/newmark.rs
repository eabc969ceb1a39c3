//! Newmark's average acceleration method (eq. 37) for the 1D bar in the classical displacement
//! formulation with linear elements: the paper's second baseline (Fig. 4 and 9).
//!
//! **Parameters.** The paper writes eq. 37 as `u^{n+1} = u^n + dt v^n + dt^2/2 [(1 - beta) a^n +
//! beta a^{n+1}]` with `beta = gamma = 0.5`. In the usual notation (Hughes) the displacement
//! update is `dt^2 [(1/2 - beta_N) a^n + beta_N a^{n+1}]`, so the paper's `beta = 0.5` is
//! `beta_N = beta / 2 = 1/4`: the trapezoidal rule, unconditionally stable and without numerical
//! damping. `gamma = 1/2` in both notations.
//!
//! **Discretisation.** Nodes are the real particles; consistent mass `M` (`rho h [1/3 1/6; 1/6
//! 1/3]` per element) and stiffness `K` (`E/h [1 -1; -1 1]`). Each step solves the tridiagonal
//! system `(M / (beta_N dt^2) + K) u^{n+1} = f_vp + M u* / (beta_N dt^2)` for the free nodes
//! (Thomas algorithm on fixed-capacity arrays, no allocation), `u*` the Newmark predictor.
//!
//! **Boundaries.** The ends are prescribed kinematically: at `x = 0` the velocity is the loading
//! pulse, the displacement its integral and the acceleration zero (the jumps of the pulse are
//! impulses absorbed by the prescribed node; integrating them with the trapezoidal rule would make
//! the node's velocity flip sign every step forever); `x = L` is fixed.
//!
//! **Viscoplasticity** (Perzyna, the same source as TSPH: [`Material`]'s, with the same rate
//! limit): element stress `sigma = E (eps - eps_vp)`; after each step `eps_vp` advances
//! explicitly by `dt` times the Perzyna rate at the new stress, and enters the next step's load
//! as `f_vp = sum_e B^T E eps_vp h`.

use crate::boundary::TimeFunction;
use crate::error::{positive, Error, Field, Result, Set};
use crate::material::{Exhausted, Material};
use crate::Real;

/// The bar for Newmark: `nodes` on `[0, length]`, pushed at `x = 0` with `loading`, fixed at
/// `x = length`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewmarkBar<T> {
    /// Length \[m\].
    pub length: T,
    /// Nodes (the real particles).
    pub nodes: usize,
    /// Material.
    pub material: Material<T>,
    /// Velocity imposed at `x = 0` \[m/s\].
    pub loading: TimeFunction<T>,
    /// Time step \[s\].
    pub dt: T,
}

/// Fixed-capacity storage for up to `N` nodes. Only numbers: zero is a valid empty value.
#[derive(Debug, Clone, bytemuck::Zeroable)]
pub struct NewmarkWorkspace<T: Real, const N: usize> {
    u: [T; N],
    v: [T; N],
    a: [T; N],
    ustar: [T; N],
    fvp: [T; N],
    eps_vp: [T; N],
    evp: [T; N],
    sigma: [T; N],
    cp: [T; N],
    dp: [T; N],
}

impl<T: Real, const N: usize> NewmarkWorkspace<T, N> {
    /// Empty storage.
    pub const fn new() -> Self {
        NewmarkWorkspace {
            u: [T::ZERO; N],
            v: [T::ZERO; N],
            a: [T::ZERO; N],
            ustar: [T::ZERO; N],
            fvp: [T::ZERO; N],
            eps_vp: [T::ZERO; N],
            evp: [T::ZERO; N],
            sigma: [T::ZERO; N],
            cp: [T::ZERO; N],
            dp: [T::ZERO; N],
        }
    }
}

impl<T: Real, const N: usize> Default for NewmarkWorkspace<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

/// The Newmark run of a bar.
#[derive(Debug)]
pub struct Newmark<'w, T: Real, const N: usize> {
    bar: NewmarkBar<T>,
    ws: &'w mut NewmarkWorkspace<T, N>,
    step: u64,
    failed: Option<Error>,
}

impl<T: Real> TimeFunction<T> {
    /// `int_0^t f(s) ds` for `t >= 0`.
    pub fn integral(&self, t: T) -> T {
        match *self {
            TimeFunction::Constant(v) => v * t,
            TimeFunction::Pulse { value, duration } => {
                let on = if t < duration * T::of(1.0 - 1e-9) { t } else { duration };
                value * on.r_max(T::ZERO)
            }
            _ => T::of(self.antiderivative(t.f64()) - self.antiderivative(0.0)),
        }
    }
}

impl<'w, T: Real, const N: usize> Newmark<'w, T, N> {
    /// Validates the bar and sets the initial state (at rest, the loading velocity at `x = 0`).
    ///
    /// # Errors
    ///
    /// [`Material::validate`]'s errors; [`Error::NonFinite`] or [`Error::OutOfRange`] for `length`
    /// and `dt`; [`Error::OutOfRange`] (`particles`) for fewer than 3 nodes; [`Error::Capacity`] if
    /// the nodes exceed `N`.
    pub fn new(bar: NewmarkBar<T>, ws: &'w mut NewmarkWorkspace<T, N>) -> Result<Self> {
        bar.material.validate()?;
        positive("length", bar.length)?;
        positive("dt", bar.dt)?;
        if bar.nodes < 3 {
            return Err(Error::OutOfRange {
                name: "particles",
                requirement: "at least 3 for Newmark",
            });
        }
        if bar.nodes > N {
            return Err(Error::Capacity {
                what: "nodes",
                needed: bar.nodes,
                capacity: N,
            });
        }
        for arr in [
            &mut ws.u, &mut ws.v, &mut ws.a, &mut ws.ustar, &mut ws.fvp, &mut ws.eps_vp, &mut ws.evp,
            &mut ws.sigma, &mut ws.cp, &mut ws.dp,
        ] {
            for x in arr.iter_mut().take(bar.nodes) {
                *x = T::ZERO;
            }
        }
        if let Some(v0) = ws.v.get_mut(0) {
            *v0 = bar.loading.at(T::ZERO);
        }
        Ok(Newmark {
            bar,
            ws,
            step: 0,
            failed: None,
        })
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Current time \[s\].
    pub fn time(&self) -> T {
        T::of(self.step as f64) * self.bar.dt
    }

    /// Number of elements (`nodes - 1`).
    pub fn elements(&self) -> usize {
        self.bar.nodes - 1
    }

    /// Equivalent viscoplastic strain of element `e` (0 outside).
    pub fn element_evp(&self, e: usize) -> T {
        self.ws.evp.get(e).copied().unwrap_or(T::ZERO)
    }

    /// Kinetic energy with the consistent mass plus elastic strain energy [J per unit
    /// cross-section]: `v^T M v / 2 + sum_e E (eps - eps_vp)^2 h / 2`. The average acceleration
    /// method conserves it exactly for a linear system with constant boundary data.
    pub fn energy(&self) -> T {
        let n = self.bar.nodes.min(N);
        let h = self.bar.length / T::of((n - 1) as f64);
        let rho = self.bar.material.density;
        let half = T::of(0.5);
        let mut e = T::ZERO;
        for k in 0..n - 1 {
            let (va, vb) = (self.ws.v[k], self.ws.v[k + 1]);
            // Element mass rho h [1/3 1/6; 1/6 1/3].
            e += half * rho * h * ((va * va + vb * vb) / T::of(3.0) + va * vb / T::of(3.0));
            let s = self.ws.sigma[k];
            e += half * s * s / self.bar.material.young * h;
        }
        e
    }

    /// The state arrays (for checkpoints): nodal `u, v, a, f_vp`, element `eps_vp, evp, sigma`,
    /// each `nodes` long.
    pub fn state(&self) -> [&[T]; 7] {
        let n = self.bar.nodes.min(N);
        let w = &*self.ws;
        [&w.u[..n], &w.v[..n], &w.a[..n], &w.fvp[..n], &w.eps_vp[..n], &w.evp[..n], &w.sigma[..n]]
    }

    /// Restores a state saved with [`Newmark::state`] at step `step`.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if an array's length is not the bar's node count.
    pub fn restore(&mut self, step: u64, arrays: [&[T]; 7]) -> Result<()> {
        let n = self.bar.nodes.min(N);
        if arrays.iter().any(|a| a.len() != n) {
            return Err(Error::Invalid {
                what: "restored state has another node count",
            });
        }
        let w = &mut *self.ws;
        let dst = [&mut w.u, &mut w.v, &mut w.a, &mut w.fvp, &mut w.eps_vp, &mut w.evp, &mut w.sigma];
        for (d, a) in dst.into_iter().zip(arrays.iter()) {
            d[..n].copy_from_slice(a);
        }
        self.step = step;
        self.failed = None;
        Ok(())
    }

    /// Largest nodal speed now \[m/s\].
    pub fn max_speed(&self) -> T {
        self.ws
            .v
            .iter()
            .take(self.bar.nodes)
            .fold(T::ZERO, |m, v| m.r_max(v.r_abs()))
    }

    /// A field at reference position `x`: stress (`Field::Stress(0)`) of the element holding `x`
    /// (the last one at `x = L`), velocity (`Field::Velocity(0)`) interpolated linearly between
    /// nodes, `Field::Evp` of the element.
    pub fn sample(&self, field: Field, x: T) -> T {
        let n = self.bar.nodes;
        let h = self.bar.length / T::of((n - 1) as f64);
        let q = (x / h).r_max(T::ZERO);
        let e = (q.r_floor().f64() as usize).min(n - 2);
        let frac = q - T::of(e as f64);
        let get = |a: &[T; N], i: usize| a.get(i).copied().unwrap_or(T::ZERO);
        match field {
            Field::Velocity(_) => {
                get(&self.ws.v, e) * (T::ONE - frac) + get(&self.ws.v, e + 1) * frac
            }
            Field::Evp => get(&self.ws.evp, e),
            Field::Stress(_) => get(&self.ws.sigma, e),
        }
    }

    /// One step `t^n -> t^{n+1}`.
    ///
    /// # Errors
    ///
    /// [`Error::NonFiniteState`] if a value became non-finite, [`Error::YieldExhausted`] if the
    /// yield stress softened to zero without a residual strength. After an error the solver stays
    /// failed and returns the same error.
    pub fn step(&mut self) -> Result<T> {
        if let Some(e) = self.failed {
            return Err(e);
        }
        let r = self.step_inner();
        if let Err(e) = r {
            self.failed = Some(e);
        }
        r
    }

    fn step_inner(&mut self) -> Result<T> {
        let b = self.bar;
        let n = b.nodes.min(N);
        let dt = b.dt;
        let step = crate::state::next_step(self.step)?;
        let t1 = T::of(step as f64) * dt;
        let beta = T::of(0.25);
        let gamma = T::of(0.5);
        let h = b.length / T::of((n - 1) as f64);
        let (rho, e_mod) = (b.material.density, b.material.young);
        let m_diag = rho * h * T::of(2.0 / 3.0);
        let m_off = rho * h / T::of(6.0);
        let k_diag = T::of(2.0) * e_mod / h;
        let k_off = -e_mod / h;
        let c = T::ONE / (beta * dt * dt);
        let ws = &mut *self.ws;
        // Predictor.
        for i in 0..n {
            ws.ustar[i] = ws.u[i] + dt * ws.v[i] + (T::of(0.5) - beta) * dt * dt * ws.a[i];
        }
        // Prescribed ends at t1.
        let u_left = b.loading.integral(t1);
        let (v_left, a_left) = (b.loading.at(t1), T::ZERO);
        // Tridiagonal system for the free nodes 1..n-1 (exclusive): A u = r.
        let (a_d, a_o) = (m_diag * c + k_diag, m_off * c + k_off);
        let m_ = n - 2; // unknowns
        for k in 0..m_ {
            let i = k + 1;
            let mut r = ws.fvp[i] + c * (m_diag * ws.ustar[i]);
            // Mass coupling to the free neighbours through the predictor, to the prescribed ones
            // through their prescribed acceleration; stiffness coupling to the prescribed ends.
            if i >= 2 {
                r += c * m_off * ws.ustar[i - 1];
            } else {
                r -= m_off * a_left + k_off * u_left;
            }
            if i + 2 < n {
                r += c * m_off * ws.ustar[i + 1];
            } // the right end is fixed: u = 0, a = 0, no contribution
            ws.dp[k] = r;
        }
        // Thomas algorithm (constant coefficients a_o, a_d, a_o).
        if m_ >= 1 {
            ws.cp[0] = a_o / a_d;
            ws.dp[0] /= a_d;
            for k in 1..m_ {
                let den = a_d - a_o * ws.cp[k - 1];
                ws.cp[k] = a_o / den;
                ws.dp[k] = (ws.dp[k] - a_o * ws.dp[k - 1]) / den;
            }
            for k in (0..m_.saturating_sub(1)).rev() {
                ws.dp[k] -= ws.cp[k] * ws.dp[k + 1];
            }
        }
        for k in 0..m_ {
            let i = k + 1;
            let u1 = ws.dp[k];
            let a1 = (u1 - ws.ustar[i]) * c;
            ws.v[i] += dt * ((T::ONE - gamma) * ws.a[i] + gamma * a1);
            ws.a[i] = a1;
            ws.u[i] = u1;
        }
        ws.u[0] = u_left;
        ws.v[0] = v_left;
        ws.a[0] = a_left;
        ws.u[n - 1] = T::ZERO;
        ws.v[n - 1] = T::ZERO;
        ws.a[n - 1] = T::ZERO;
        // Element stresses and the viscoplastic update.
        for i in 0..n {
            ws.fvp[i] = T::ZERO;
        }
        for e in 0..n - 1 {
            let eps = (ws.u[e + 1] - ws.u[e]) / h;
            let mut s = [T::ZERO; 6];
            s[0] = e_mod * (eps - ws.eps_vp[e]);
            let src = b
                .material
                .source(1, &s, ws.evp[e], Some(dt))
                .map_err(|Exhausted| Error::YieldExhausted {
                    step,
                    set: Set::Virtual,
                    particle: e,
                })?;
            ws.eps_vp[e] -= dt * src.stress[0] / e_mod;
            ws.evp[e] += dt * src.evp;
            let sigma = e_mod * (eps - ws.eps_vp[e]);
            if !(sigma.r_finite() && ws.evp[e].r_finite()) {
                return Err(Error::NonFiniteState {
                    step,
                    set: Set::Virtual,
                    particle: e,
                    field: Field::Stress(0),
                });
            }
            ws.sigma[e] = sigma;
            let f = e_mod * ws.eps_vp[e];
            ws.fvp[e] -= f;
            ws.fvp[e + 1] += f;
        }
        for i in 0..n {
            if !(ws.u[i].r_finite() && ws.v[i].r_finite()) {
                return Err(Error::NonFiniteState {
                    step,
                    set: Set::Real,
                    particle: i,
                    field: Field::Velocity(0),
                });
            }
        }
        self.step = step;
        Ok(self.max_speed())
    }
}
