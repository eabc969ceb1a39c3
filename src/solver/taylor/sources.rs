//! Eq. 2-7 at the particles: the Perzyna source of a particle (after its finiteness check), the
//! sources of the real particles, and how a new source is stored with its zero flag.

use super::checks::{check, max_of, speed2_of};
use crate::error::{Error, Result, Set};
use crate::exec::Exec;
use crate::material::{Exhausted, Material, MaterialOf, Moduli, Source};
use crate::num::Real;
use crate::state::{stress_count, Fields, Packed, PackedSource};

/// The Perzyna source of particle `i` of `set` with unknowns `f`; softening to zero is an error
/// naming the particle and the step.
#[inline(always)]
pub(super) fn particle_source<T: Real, const D: usize>(
    mat: &Material<T>,
    moduli: &Moduli<T>,
    f: &Fields<T>,
    dt: T,
    step: u64,
    set: Set,
    i: usize,
) -> Result<Source<T>> {
    mat.source_with(moduli, D, &f.s, f.evp, Some(dt))
        .map_err(|Exhausted| Error::YieldExhausted { step, set, particle: i })
}

/// The finiteness check of particle `i` of `set`'s new unknowns, then its Perzyna source.
#[inline(always)]
pub(super) fn checked_source<T: Real, const D: usize>(
    mat: &Material<T>,
    moduli: &Moduli<T>,
    f: &Fields<T>,
    dt: T,
    step: u64,
    set: Set,
    i: usize,
) -> Result<Source<T>> {
    check(f, stress_count(D), step, set, i)?;
    particle_source::<T, D>(mat, moduli, f, dt, step, set, i)
}

/// The Perzyna sources of the real particles (and, with `checked`, the finiteness check of their
/// unknowns, particle by particle); returns their largest squared speed.
#[allow(clippy::too_many_arguments)]
pub(crate) fn sources<T: Real, const D: usize, X: Exec, const M: bool>(
    exec: &X,
    mats: &MaterialOf<'_, T, M>,
    real: &[Packed<T, D>],
    out: (&mut [PackedSource<T, D>], &mut [u8]),
    dt: T,
    step: u64,
    checked: bool,
) -> Result<T> {
    exec.run(
        out,
        |off, (ss, qs): (&mut [PackedSource<T, D>], &mut [u8])| {
            let mut speed2 = T::ZERO;
            for (k, (slot, q)) in ss.iter_mut().zip(qs.iter_mut()).enumerate() {
                let i = off + k;
                let f = real.get(i).map_or(Fields::ZERO, Packed::unpack);
                let (mat, moduli, _) = mats.at(i);
                *slot = PackedSource::pack(&if checked {
                    checked_source::<T, D>(mat, moduli, &f, dt, step, Set::Real, i)?
                } else {
                    particle_source::<T, D>(mat, moduli, &f, dt, step, Set::Real, i)?
                });
                *q = slot.quiet();
                speed2 = speed2.r_max(speed2_of::<T, D>(&f));
            }
            Ok(speed2)
        },
        max_of,
    )
}

/// Stores a particle's new source `src` in `slot` and its zero flag in `q` (`known_quiet`: the
/// source is known to be zero). A zero source over a stored zero source (flag set) is not
/// written again: the two differ at most in the signs of their zeros, which no interpolation
/// of the step can see (its sums start from `+0`, and a sum from `+0` never becomes `-0`, so a
/// `+0` or `-0` term leaves it as it is). In an elastic region the step then stores no sources
/// at all, which is memory traffic the large lattices are limited by.
#[inline(always)]
pub(super) fn store_source<T: Real, const D: usize>(slot: &mut PackedSource<T, D>, q: &mut u8, src: &Source<T>, known_quiet: bool) {
    let p = PackedSource::pack(src);
    let quiet = known_quiet || p.quiet() != 0;
    if !(quiet && *q != 0) {
        *slot = p;
    }
    *q = u8::from(quiet);
}
