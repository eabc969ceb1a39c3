//! Probes (a field sampled at a point, every step) and the history checksum shared by the host,
//! the firmware and the WASM builds.

use crate::error::{Error, Field, Result, Set};
use crate::domain::lattice::Lattice;
use crate::operator::{interpolation_weights, At, Interpolation};
use crate::state::{stress_count, Particles};
use crate::Real;

/// Most real particles one probe interpolates from.
pub const PROBE_NEIGHBOURS: usize = 32;

/// A field at a fixed reference point, interpolated from the real particles.
///
/// At a point that is a real particle (within 1e-6 of the spacing) the probe reads that particle;
/// elsewhere it uses the linear-corrected interpolation of eq. 28 with the problem's `h0`.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe<T: Real> {
    field: Field,
    weights: heapless::Vec<(u32, T), PROBE_NEIGHBOURS>,
}

impl<T: Real> Probe<T> {
    /// A probe of `field` at reference position `point`.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if the dimension does not have `field` or the point lies outside the
    /// body; the interpolation's errors ([`crate::operator::interpolation_weights`]) away from a
    /// particle.
    pub fn new<const D: usize>(lat: &Lattice<T, D>, field: Field, point: &[T; D], h0: T) -> Result<Self> {
        match field {
            Field::Stress(c) if (c as usize) < stress_count(D) => {}
            Field::Velocity(c) if (c as usize) < D => {}
            Field::Evp => {}
            _ => {
                return Err(Error::Invalid {
                    what: "probe field the dimension does not have",
                })
            }
        }
        let dx = lat.spacing();
        let counts = lat.counts();
        let mut m = [0usize; D];
        let mut on_particle = true;
        for k in 0..D {
            let ext = dx[k] * T::of((counts[k] - 1) as f64);
            let tol = T::of(1e-6) * dx[k];
            if !(point[k] >= -tol && point[k] <= ext + tol) {
                return Err(Error::Invalid {
                    what: "probe point outside the body",
                });
            }
            let q = point[k] / dx[k];
            let r = (q + T::of(0.5)).r_floor();
            if (q - r).r_abs() * dx[k] > tol {
                on_particle = false;
            }
            m[k] = (r.f64().max(0.0) as usize).min(counts[k] - 1);
        }
        let mut weights = heapless::Vec::new();
        if on_particle {
            let i = lat.linear_index(Set::Real, &m) as u32;
            weights.push((i, T::ONE)).map_err(|_| Error::Invalid { what: "probe" })?;
        } else {
            interpolation_weights(lat, Set::Real, &At::point(*point), h0, Interpolation::Linear, &mut weights)?;
        }
        Ok(Probe { field, weights })
    }

    /// The probed field.
    pub fn field(&self) -> Field {
        self.field
    }

    /// The probe's value for the real-particle unknowns `real` (as returned by
    /// [`crate::Solver::real`]).
    pub fn sample<const D: usize>(&self, real: Particles<'_, T, D>) -> T {
        let mut s = T::ZERO;
        for &(j, w) in self.weights.iter() {
            if let Some(f) = real.get(j as usize) {
                let x = match self.field {
                    Field::Stress(c) => f.s.get(c as usize).copied().unwrap_or(T::ZERO),
                    Field::Velocity(c) => f.v.get(c as usize).copied().unwrap_or(T::ZERO),
                    Field::Evp => f.evp,
                };
                s += w * x;
            }
        }
        s
    }
}

/// 64-bit FNV-1a over the little-endian bytes of `f64` samples: the history checksum.
///
/// Definition (shared by `summary.json`, the firmware and the WASM module): every probe sample, as
/// `f64`, row by row in time order and within a row in probe column order (the time column
/// excluded); the samples are the values written to `history.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Checksum(u64);

impl Checksum {
    /// FNV-1a offset basis.
    pub const fn new() -> Self {
        Checksum(0xcbf2_9ce4_8422_2325)
    }

    /// Feeds one sample.
    pub fn push(&mut self, x: f64) {
        for b in x.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// Continues a hash from a saved [`Checksum::value`].
    pub const fn resume(value: u64) -> Self {
        Checksum(value)
    }

    /// The hash so far.
    pub const fn value(&self) -> u64 {
        self.0
    }
}

impl Default for Checksum {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected value from the FNV-1a definition: hashing the 8 bytes of 0.0 (all zero) from the
    /// offset basis multiplies by the prime eight times (xor with 0 changes nothing).
    #[test]
    fn fnv1a_reference() {
        let mut c = Checksum::new();
        c.push(0.0);
        let mut h: u64 = 0xcbf29ce484222325;
        for _ in 0..8 {
            h = h.wrapping_mul(0x100000001b3);
        }
        assert_eq!(c.value(), h);
        // Published FNV-1a 64 test vector: "a" -> 0xaf63dc4c8601ec8c; 1.0f64 has bytes
        // 00 00 00 00 00 00 f0 3f, so check the byte loop against a direct computation instead.
        let mut d = Checksum::new();
        d.push(1.0);
        let mut h = 0xcbf29ce484222325u64;
        for b in [0u8, 0, 0, 0, 0, 0, 0xf0, 0x3f] {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
        assert_eq!(d.value(), h);
    }
}
