//! Linear isotropic elasticity: Hooke's law `D^e` (eq. 2 and 12; plane strain in 2D, uniaxial
//! stress in 1D).

use super::{Exhausted, Flow, Moduli, Source};
use crate::error::Result;
use crate::num::lanes::Lane;
use crate::state::Fields;
use crate::num::arith::Arith;
use crate::num::Real;

/// Elastic stress rate `D^e : sym(grad v)` (isotropic; plane strain in 2D, uniaxial `E dv/dx` in
/// 1D) from the velocity gradient `l[a][b] = d v_a / d x_b`, in the layout `xx, yy, zz, xy, yz,
/// zx`.
#[inline(always)]
pub fn elastic_rate<T: Real, V: Arith<T>, const D: usize>(young: T, m: &Moduli<T>, l: &[[V; D]; D]) -> [V; 6] {
    let zero = V::splat(T::ZERO);
    let mut r = [zero; 6];
    if D == 1 {
        r[0] = V::splat(young) * l[0][0];
        return r;
    }
    let mut e = [[zero; 3]; 3];
    for a in 0..D {
        for b in 0..D {
            e[a][b] = V::splat(T::of(0.5)) * (l[a][b] + l[b][a]);
        }
    }
    let tr = e[0][0] + e[1][1] + e[2][2];
    let lam = V::splat(m.lam);
    let two_g = V::splat(T::of(2.0) * m.g);
    r[0] = lam * tr + two_g * e[0][0];
    r[1] = lam * tr + two_g * e[1][1];
    r[2] = lam * tr + two_g * e[2][2];
    r[3] = two_g * e[0][1];
    if D == 3 {
        r[4] = two_g * e[1][2];
        r[5] = two_g * e[2][0];
    }
    r
}

/// The elastic model ([`super::Model::Elastic`]): no yield surface, no source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Elastic;

impl<T: Real> Flow<T> for Elastic {
    /// No parameters of its own.
    fn validate(&self) -> Result<()> {
        Ok(())
    }

    /// Never yields.
    fn yield_stress(&self, _evp: T) -> Option<T> {
        None
    }

    /// Zero.
    #[inline(always)]
    fn source(&self, _: T, _: &Moduli<T>, _: usize, _: &[T; 6], _: T, _: Option<T>) -> core::result::Result<Source<T>, Exhausted> {
        Ok(Source::default())
    }

    /// Always: the source is zero.
    #[inline(always)]
    fn surely_elastic<const D: usize>(&self, _: &Fields<Lane<T>>) -> bool {
        true
    }
}
