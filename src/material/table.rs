//! A body of several materials: the fixed-capacity table of the further materials of a
//! [`crate::Problem`] (material 0 is [`crate::Problem::material`]) and what a step reads of the
//! material of each particle.
//!
//! Every particle, real and virtual, carries a material index (a `u8` in the workspace, set by
//! [`crate::Solver::assign_materials`]; all zero until then). A real particle takes the material
//! at its lattice node, a virtual particle the material at its cell's centroid, also where an
//! interface cuts the cell. Each particle's own density and moduli enter its own update (the
//! stress rate its moduli, the velocity rate its density), so a welded interface (velocity and
//! traction continuous) needs nothing more: the virtual values between two particles of
//! different materials are one flux both of them difference.

use super::{Material, Moduli};
use crate::error::{Error, Result};
use crate::num::Real;

/// The first bit of a virtual particle's material index in the workspace's per-target flags
/// (`Workspace::shift`).
pub(crate) const VIRT_MATERIAL_BIT: u32 = 2;
/// The first bit of a real particle's material index there.
pub(crate) const REAL_MATERIAL_BIT: u32 = 5;
/// The lane-shift bits there (below the material indices).
pub(crate) const SHIFT_BITS: u8 = 0b11;

/// Most materials of one problem (indices `0 .. MAX_MATERIALS`).
pub const MAX_MATERIALS: usize = 8;

/// The further materials of a problem, indices `1 ..`: empty for a body of one material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Materials<T> {
    more: [Option<Material<T>>; MAX_MATERIALS - 1],
}

impl<T: Copy> Default for Materials<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Copy> Materials<T> {
    /// No further material.
    pub const fn new() -> Self {
        Materials { more: [None; MAX_MATERIALS - 1] }
    }

    /// Appends a material; returns its index (1 for the first one pushed).
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] when the table already holds [`MAX_MATERIALS`] materials together
    /// with material 0.
    pub fn push(&mut self, m: Material<T>) -> Result<u8> {
        let n = self.len();
        let slot = self.more.get_mut(n).ok_or(Error::Capacity { what: "materials", needed: n + 2, capacity: MAX_MATERIALS })?;
        *slot = Some(m);
        Ok((n + 1) as u8)
    }

    /// Number of further materials.
    pub fn len(&self) -> usize {
        self.more.iter().take_while(|m| m.is_some()).count()
    }

    /// `true` for a body of one material.
    pub fn is_empty(&self) -> bool {
        self.more.first().is_none_or(|m| m.is_none())
    }

    /// Further material `index` (1 is the first one); `None` for 0 and beyond the table.
    pub fn get(&self, index: usize) -> Option<&Material<T>> {
        index.checked_sub(1).and_then(|k| self.more.get(k)).and_then(|m| m.as_ref())
    }
}

/// One material's constants as a step reads them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Props<T> {
    pub(crate) mat: Material<T>,
    pub(crate) moduli: Moduli<T>,
    pub(crate) inv_rho: T,
}

impl<T: Real> Props<T> {
    /// The constants of `mat` (the same operations as the one-material step).
    pub(crate) fn of(mat: &Material<T>) -> Self {
        Props { mat: *mat, moduli: mat.moduli(), inv_rho: T::ONE / mat.density }
    }
}

/// The per-particle materials of a multi-material step: every material's constants and one
/// set's particle indices, bits `bit .. bit + 3` of the workspace's per-target flag bytes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PerParticle<'a, T> {
    pub(crate) props: &'a [Props<T>; MAX_MATERIALS],
    pub(crate) flags: &'a [u8],
    pub(crate) bit: u32,
}

impl<T> PerParticle<'_, T> {
    /// The material index of particle `i`.
    #[inline(always)]
    pub(crate) fn index(&self, i: usize) -> usize {
        self.flags.get(i).map_or(0, |&m| ((m >> self.bit) & 7) as usize)
    }
}

/// What a step reads of the material of particle `i`: one material for the whole body (`M`
/// false: the one-material step, unchanged, compiled without a look-up), or each particle's own
/// (`M` true, with `multi` set).
#[derive(Debug, Clone, Copy)]
pub(crate) struct MaterialOf<'a, T, const M: bool> {
    pub(crate) mat: &'a Material<T>,
    pub(crate) moduli: &'a Moduli<T>,
    pub(crate) inv_rho: T,
    pub(crate) multi: Option<PerParticle<'a, T>>,
}

impl<'a, T: Real, const M: bool> MaterialOf<'a, T, M> {
    /// The material, moduli and inverse density of particle `i`.
    #[inline(always)]
    pub(crate) fn at(&self, i: usize) -> (&'a Material<T>, &'a Moduli<T>, T) {
        if M {
            if let Some(m) = self.multi {
                let p = m.props.get(m.index(i)).unwrap_or(&m.props[0]);
                return (&p.mat, &p.moduli, p.inv_rho);
            }
        }
        (self.mat, self.moduli, self.inv_rho)
    }
}
