//! The checks of a step's new values: finiteness (naming the step, set, particle and field) and
//! the largest speed.

use crate::error::{Error, Field, Result, Set};
use crate::num::Real;
use crate::state::Fields;

/// The larger of two squared speeds (exact, and the same in any order: the values are finite).
pub(super) fn max_of<T: Real>(a: T, b: T) -> T {
    a.r_max(b)
}

/// Squared speed of one particle.
#[inline(always)]
pub(super) fn speed2_of<T: Real, const D: usize>(f: &Fields<T>) -> T {
    let mut s = T::ZERO;
    for k in 0..D {
        s += f.v[k] * f.v[k];
    }
    s
}

/// The finiteness check of one particle's new unknowns `f` (the first `ns` stress components):
/// an error naming the step, the set, the particle and the first non-finite field.
pub(super) fn check<T: Real>(f: &Fields<T>, ns: usize, step: u64, set: Set, particle: usize) -> Result<()> {
    let bad = |field| Err(Error::NonFiniteState {
        step,
        set,
        particle,
        field,
    });
    for (c, x) in f.s.iter().enumerate().take(ns) {
        if !x.r_finite() {
            return bad(Field::Stress(c as u8));
        }
    }
    for (c, x) in f.v.iter().enumerate() {
        if !x.r_finite() {
            return bad(Field::Velocity(c as u8));
        }
    }
    if !f.evp.r_finite() {
        return bad(Field::Evp);
    }
    Ok(())
}
