//! Perzyna elasto-viscoplasticity (eq. 3-7) with a von Mises yield surface and linear hardening
//! or softening of the yield stress: its parameters, their checks and its source.

use super::{deviator, von_mises_square_of, Exhausted, Flow, Moduli, Source};
use crate::error::{finite, non_negative, positive, Error, Result};
use crate::num::lanes::{Lane, LANES};
use crate::num::Real;
use crate::state::Fields;

/// Perzyna parameters (eq. 3-6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perzyna<T> {
    /// Initial yield stress `sigma0` \[Pa\], > 0.
    pub yield_stress: T,
    /// Hardening (> 0) or softening (< 0) modulus `H` \[Pa\].
    pub hardening: T,
    /// Fluidity `gamma` \[1/s\], >= 0.
    pub fluidity: T,
    /// Exponent `N` of `phi` \[-\], >= 0.
    pub exponent: T,
    /// Floor of the softened yield stress \[Pa\], in `[0, yield_stress)`. Zero: softening to zero is
    /// an error.
    pub residual_yield: T,
}

impl<T: Real> Flow<T> for Perzyna<T> {
    /// `yield_stress` positive, `hardening` finite, `fluidity`, `exponent`, `residual_yield` zero
    /// or positive, `residual_yield` below `yield_stress`.
    fn validate(&self) -> Result<()> {
            positive("yield_stress", self.yield_stress)?;
            finite("hardening", self.hardening)?;
            non_negative("fluidity", self.fluidity)?;
            non_negative("exponent", self.exponent)?;
            non_negative("residual_yield", self.residual_yield)?;
            if self.residual_yield >= self.yield_stress {
                return Err(Error::OutOfRange {
                    name: "residual_yield",
                    requirement: "below yield_stress",
                });
            }
        Ok(())
    }

    /// `F0 = max(sigma0 + H evp, residual)` (eq. 6).
    fn yield_stress(&self, evp: T) -> Option<T> {
        Some((self.yield_stress + self.hardening * evp).r_max(self.residual_yield))
    }

    /// Eq. 3-7, with the rate limited over `horizon` (see [`super::Material::source`]).
    #[inline]
    fn source(&self, young: T, m: &Moduli<T>, d: usize, s: &[T; 6], evp: T, horizon: Option<T>) -> core::result::Result<Source<T>, Exhausted> {
        let mut out = Source::default();
        let p = self;
        let f0 = (p.yield_stress + p.hardening * evp).r_max(p.residual_yield);
        if !(f0 > T::ZERO) {
            return Err(Exhausted);
        }
        // F = sqrt(q). A q at most `f0^2 (1 - 4 eps)` (rounded products) is at most f0^2 in exact
        // arithmetic, so sqrt(q) rounds to at most f0: the particle is elastic, decided without
        // the square root (the common case; a square root is also slow where a libm `sqrtsd`
        // meets AVX code). Any other q takes the exact test below, so the outcome is bit for bit
        // that of `F > F0` (NaN included). Guarded against an f0^2 outside the normal range.
        let f = if d == 1 {
            s[0].r_abs()
        } else {
            let q = von_mises_square_of::<T, T>(s);
            let f0s = f0 * f0;
            if f0s >= T::MIN_NORMAL && f0s.r_finite() && q <= f0s * (T::ONE - T::of(4.0) * T::EPS) {
                return Ok(out);
            }
            q.r_sqrt()
        };
        if !(f > f0) {
            return Ok(out);
        }
        let x = (f - f0) / f0;
        // <phi> for F > F0; N = 0 gives 1 (the Heaviside case of eq. 38).
        // Small whole exponents by multiplication (faster than pow, and exact for N = 1).
        let phi = if p.exponent == T::ZERO {
            T::ONE
        } else if p.exponent == T::ONE {
            x
        } else if p.exponent == T::of(2.0) {
            x * x
        } else {
            x.r_pow(p.exponent)
        };
        let mut rate = p.fluidity * phi;
        let stiffness = if d == 1 {
            young
        } else {
            T::of(3.0) * m.g
        };
        if let Some(h) = horizon {
            let cap = (f - f0) / (stiffness * h);
            if rate > cap {
                rate = cap;
            }
        }
        out.evp = rate;
        if d == 1 {
            let sign = if s[0] < T::ZERO { -T::ONE } else { T::ONE };
            out.stress[0] = -young * rate * sign;
        } else {
            let (dev, _) = deviator(s);
            let k = -stiffness * rate / f;
            for c in 0..6 {
                out.stress[c] = k * dev[c];
            }
        }
        Ok(out)
    }

    /// `F0 > 0` and, in 1D, `!(|sigma| > F0)`, in 2D and 3D `3 J2 <= F0^2 (1 - 4 eps)` with
    /// `F0^2` normal and finite: the same operations as [`Flow::source`], one lane per particle.
    #[inline(always)]
    fn surely_elastic<const D: usize>(&self, u: &Fields<Lane<T>>) -> bool {
        let p = self;
        // F0 per lane: `r_max` element-wise (the larger, the first when not smaller).
        let y = Lane::splat(p.yield_stress) + Lane::splat(p.hardening) * u.evp;
        let r = p.residual_yield;
        let f0 = Lane(y.0.map(|x| if r > x { r } else { x }));
        // No short-circuit: the tests of all lanes are formed side by side (`&`, not `&&`).
        let mut ok = true;
        if D == 1 {
            for l in 0..LANES {
                ok &= (f0.0[l] > T::ZERO) & !(u.s[0].0[l].r_abs() > f0.0[l]);
            }
            return ok;
        }
        let q = von_mises_square_of::<T, Lane<T>>(&u.s);
        let f0s = f0 * f0;
        let bound = f0s * Lane::splat(T::ONE - T::of(4.0) * T::EPS);
        for l in 0..LANES {
            ok &= (f0.0[l] > T::ZERO) & (f0s.0[l] >= T::MIN_NORMAL) & f0s.0[l].r_finite() & (q.0[l] <= bound.0[l]);
        }
        ok
    }
}
