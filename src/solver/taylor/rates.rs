//! Eq. 14: the rates `dU/dt` of the stress-velocity equations from the gradients and the source,
//! written once over [`Arith`] for the scalar and the lane paths.

use crate::material::{elastic_rate, Material, Moduli, Source};
use crate::num::arith::Arith;
use crate::num::Real;
use crate::state::{self, stress_index, Fields};

/// Rates `dU/dt` from the velocity gradient `gv`, the stress gradients `gs` (only the in-plane
/// components are read) and the viscoplastic source (`src_s`, `src_evp`): `d sigma/dt =
/// D^e : sym(grad v) + S`, `d v_a/dt = (sum_b d sigma_ab / d x_b) / rho`, `d evp/dt = gamma <phi>`.
///
/// `src_evp` is an interpolation of the neighbours' `gamma <phi>`, each non-negative; near a
/// boundary the corrected weights extrapolate (some are negative) and the sum can fall below zero.
/// The rate of `evp` is then taken as zero: an equivalent plastic strain never decreases (eq. 6:
/// `evp` is the time integral of `gamma <phi> >= 0`). Departs from the printed scheme, which
/// interpolates `evp`'s source like the others; inside the body the weights are positive and
/// nothing changes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn rates<T: Real, V: Arith<T>, const D: usize>(
    young: T,
    m: &Moduli<T>,
    inv_rho: T,
    gv: &[[V; D]; D],
    gs: &[[V; D]; 6],
    src_s: &[V; 6],
    src_evp: V,
) -> Fields<V> {
    let mut r = state::zero::<T, V>();
    let el = elastic_rate::<T, V, D>(young, m, gv);
    for c in 0..6 {
        r.s[c] = el[c] + src_s[c];
    }
    for a in 0..D {
        let mut div = V::splat(T::ZERO);
        for b in 0..D {
            div += gs[stress_index(a, b)][b];
        }
        r.v[a] = div * V::splat(inv_rho);
    }
    r.evp = src_evp.non_negative();
    r
}

/// [`rates`] for one particle, its source as a [`Source`].
#[inline(always)]
pub(super) fn rates_of<T: Real, const D: usize>(
    mat: &Material<T>,
    m: &Moduli<T>,
    inv_rho: T,
    gv: &[[T; D]; D],
    gs: &[[T; D]; 6],
    src: &Source<T>,
) -> Fields<T> {
    rates::<T, T, D>(mat.young, m, inv_rho, gv, gs, &src.stress, src.evp)
}
