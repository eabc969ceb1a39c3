//! The unknowns carried by each particle.

use crate::Real;

/// Unknowns of one particle: the vector `U` of eq. 14 plus the equivalent viscoplastic strain.
///
/// Stress layout `xx, yy, zz, xy, yz, zx` \[Pa\], tension positive; velocity \[m/s\]; unused
/// components (for instance all but `s[0]`, `v[0]` in 1D) stay zero.
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub struct Fields<T> {
    /// Cauchy stress \[Pa\], tension positive.
    pub s: [T; 6],
    /// Velocity \[m/s\].
    pub v: [T; 3],
    /// Equivalent viscoplastic strain `evp` \[-\] (eq. 6).
    pub evp: T,
}

impl<T: Real> Fields<T> {
    /// All zero.
    pub const ZERO: Self = Fields {
        s: [T::ZERO; 6],
        v: [T::ZERO; 3],
        evp: T::ZERO,
    };

    /// `self += w * o` on the components dimension `D` uses (the others are zero in both).
    #[inline(always)]
    pub fn add_scaled_in<const D: usize>(&mut self, w: T, o: &Self) {
        crate::lanes::add_scaled::<T, T, D>(self, w, o)
    }

    /// `self += w * o`, component-wise.
    #[inline(always)]
    pub fn add_scaled(&mut self, w: T, o: &Self) {
        for c in 0..6 {
            self.s[c] += w * o.s[c];
        }
        for c in 0..3 {
            self.v[c] += w * o.v[c];
        }
        self.evp += w * o.evp;
    }
}

/// Number of stress components tracked in dimension `d`: 1 (uniaxial bar), 4 (plane strain:
/// `xx, yy, zz, xy`), 6.
pub const fn stress_count(d: usize) -> usize {
    match d {
        1 => 1,
        2 => 4,
        _ => 6,
    }
}
