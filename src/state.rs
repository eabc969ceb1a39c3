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

/// Read access to one particle's unknowns, component by component: what the step's operators
/// read of a particle set, whichever way the set is stored ([`Fields`] for the real particles,
/// the public view; [`Packed`] for the workspace's private virtual particles). Components beyond
/// what the storage holds read as zero (they are zero in a [`Fields`] of that dimension too).
pub(crate) trait Unknowns<T: Real>: Copy {
    /// All zero.
    const ZERO: Self;
    /// Stress component `c` (layout of [`Fields::s`]).
    fn stress_at(&self, c: usize) -> T;
    /// Velocity component `c`.
    fn vel_at(&self, c: usize) -> T;
    /// The equivalent viscoplastic strain.
    fn evp_of(&self) -> T;
}

impl<T: Real> Unknowns<T> for Fields<T> {
    const ZERO: Self = Fields::<T>::ZERO;
    #[inline(always)]
    fn stress_at(&self, c: usize) -> T {
        self.s.get(c).copied().unwrap_or(T::ZERO)
    }
    #[inline(always)]
    fn vel_at(&self, c: usize) -> T {
        self.v.get(c).copied().unwrap_or(T::ZERO)
    }
    #[inline(always)]
    fn evp_of(&self) -> T {
        self.evp
    }
}

/// One particle's unknowns as the workspace stores them in dimension `D`: the first `2 D`
/// stress components of [`Fields::s`] in its order (1D: `xx` and an unused `yy`; 2D: `xx, yy,
/// zz, xy`; 3D: all six), the `D` velocities and `evp`: 4, 7 and 10 numbers in 1D, 2D and 3D
/// where [`Fields`] always holds 10. Packing and unpacking copy the numbers (the components the
/// dimension does not use are zero in a [`Fields`] of the step, and stay zero), so a step on
/// packed values computes the same bits.
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Zeroable)]
pub(crate) struct Packed<T, const D: usize> {
    s: [[T; D]; 2],
    v: [T; D],
    evp: T,
}

impl<T: Real, const D: usize> Packed<T, D> {
    /// All zero.
    pub(crate) const ZERO: Self = Packed {
        s: [[T::ZERO; D]; 2],
        v: [T::ZERO; D],
        evp: T::ZERO,
    };

    /// The components of `f` that dimension `D` stores.
    #[inline(always)]
    pub(crate) fn pack(f: &Fields<T>) -> Self {
        let mut p = Self::ZERO;
        for (d, x) in p.s.as_flattened_mut().iter_mut().zip(f.s.iter()) {
            *d = *x;
        }
        for (d, x) in p.v.iter_mut().zip(f.v.iter()) {
            *d = *x;
        }
        p.evp = f.evp;
        p
    }

    /// As [`Fields`], the components not stored zero.
    #[inline(always)]
    pub(crate) fn unpack(&self) -> Fields<T> {
        let mut f = Fields::ZERO;
        for (d, x) in f.s.iter_mut().zip(self.s.as_flattened().iter()) {
            *d = *x;
        }
        for (d, x) in f.v.iter_mut().zip(self.v.iter()) {
            *d = *x;
        }
        f.evp = self.evp;
        f
    }
}

impl<T: Real, const D: usize> Unknowns<T> for Packed<T, D> {
    const ZERO: Self = Packed::<T, D>::ZERO;
    #[inline(always)]
    fn stress_at(&self, c: usize) -> T {
        self.s.as_flattened().get(c).copied().unwrap_or(T::ZERO)
    }
    #[inline(always)]
    fn vel_at(&self, c: usize) -> T {
        self.v.get(c).copied().unwrap_or(T::ZERO)
    }
    #[inline(always)]
    fn evp_of(&self) -> T {
        self.evp
    }
}

/// Read access to one particle's viscoplastic source, like [`Unknowns`].
pub(crate) trait Sources<T: Real>: Copy {
    /// All zero.
    const ZERO: Self;
    /// Stress-rate component `c` (layout of [`Fields::s`]).
    fn src_stress_at(&self, c: usize) -> T;
    /// The rate of `evp`.
    fn src_evp(&self) -> T;
}

impl<T: Real> Sources<T> for crate::material::Source<T> {
    const ZERO: Self = crate::material::Source { stress: [T::ZERO; 6], evp: T::ZERO };
    #[inline(always)]
    fn src_stress_at(&self, c: usize) -> T {
        self.stress.get(c).copied().unwrap_or(T::ZERO)
    }
    #[inline(always)]
    fn src_evp(&self) -> T {
        self.evp
    }
}

/// One particle's source as the workspace stores it in dimension `D` (the first `2 D` stress
/// rates and the rate of `evp`: 3, 5 and 7 numbers where [`crate::material::Source`] holds 7),
/// like [`Packed`].
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Zeroable)]
pub(crate) struct PackedSource<T, const D: usize> {
    stress: [[T; D]; 2],
    evp: T,
}

impl<T: Real, const D: usize> PackedSource<T, D> {
    /// All zero.
    pub(crate) const ZERO: Self = PackedSource {
        stress: [[T::ZERO; D]; 2],
        evp: T::ZERO,
    };

    /// The components of `s` that dimension `D` stores.
    #[inline(always)]
    pub(crate) fn pack(s: &crate::material::Source<T>) -> Self {
        let mut p = Self::ZERO;
        for (d, x) in p.stress.as_flattened_mut().iter_mut().zip(s.stress.iter()) {
            *d = *x;
        }
        p.evp = s.evp;
        p
    }
}

impl<T: Real, const D: usize> PackedSource<T, D> {
    /// 1 when every component is zero (`+0` or `-0`), else 0 (`Workspace::real_quiet`).
    #[inline(always)]
    pub(crate) fn quiet(&self) -> u8 {
        u8::from(self.stress.as_flattened().iter().all(|x| *x == T::ZERO) && self.evp == T::ZERO)
    }
}

impl<T: Real, const D: usize> Sources<T> for PackedSource<T, D> {
    const ZERO: Self = PackedSource::<T, D>::ZERO;
    #[inline(always)]
    fn src_stress_at(&self, c: usize) -> T {
        self.stress.as_flattened().get(c).copied().unwrap_or(T::ZERO)
    }
    #[inline(always)]
    fn src_evp(&self) -> T {
        self.evp
    }
}
