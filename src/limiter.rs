//! Shock capturing: the half-step values of the two-step scheme limited in the characteristic
//! variables (a TVD Lax-Wendroff scheme in the form of Davis: Lax-Wendroff plus a limited
//! dissipation).
//!
//! On the nearest-neighbour lattice (`h / dx = 0.6`) the 1D scheme is the staggered two-step
//! Lax-Wendroff scheme: the virtual particle between real particles `i` and `i + 1` carries the
//! interface state `U_I^{n+1/2}` whose flux the second step differences. Along a lattice axis `k`
//! the stress-velocity equations split into waves: for the longitudinal wave (modulus `M`,
//! impedance `Z = rho c`) the characteristic variables are `w- = sigma_kk - Z v_k`, carried
//! towards `+x_k` at speed `c`, and `w+ = sigma_kk + Z v_k`, carried towards `-x_k`; for the shear
//! wave in the plane `(k, t)` the same with `sigma_kt`, `v_t` and the shear modulus. Written in
//! these variables, the half-step value of Lax-Wendroff is
//! `w_I = upwind state + s/2 (1 - nu) Delta w_I`, where `s = +-1` is the direction of the wave,
//! `nu` its Courant number `c dt / dx_k` and `Delta w_I` the difference of `w` across the
//! interface. A flux-limited (Sweby) scheme multiplies that second-order part by `phi(r)`, with
//! `r` the ratio of the upwind interface's difference to this one's:
//!
//! `w_I = w_I^LW - s/2 (1 - nu) (Delta w_I - B(Delta w_up, Delta w_I))`,  `B(a, b) = phi(a/b) b`.
//!
//! With `phi = 1` this is the paper's scheme, with `phi = 0` Godunov's upwind scheme, and with a
//! TVD limiter a scheme that creates no new extrema in 1D. The correction vanishes where the
//! solution is smooth (`B(a, b) = b` for `a = b`) and, whatever `phi`, at `nu = 1`: a 1D pulse at
//! Courant number 1 is still transported exactly. The normal stresses across `k` (`sigma_tt`,
//! and `sigma_zz` in plane strain) ride on the longitudinal wave with `lambda / M` of its stress
//! jump and get that share of its correction. In 2D and 3D the corrections of the axes add
//! (unsplit); the source terms are not limited (they enter the half step as in the paper).
//!
//! `Delta w_I` is `dx_k` times the gradient the first step computes anyway at the virtual
//! particle; the upwind difference is that of the next virtual particle along the axis. At the
//! first and last virtual particles along an axis that neighbour does not exist, and the wave
//! entering there comes from the face. Its upwind difference is then the mirror image of the
//! wave leaving through the face: where the face prescribes the velocity component of the wave
//! (`v_k` for the longitudinal one, `v_t` for a shear one) a mirror that reverses the velocity
//! gives `Delta w_up = -Delta w_out`; where it prescribes the stress (`sigma_kk`, `sigma_kt`) a
//! mirror that reverses the stress gives `+Delta w_out` (exact for a fixed and a free end, and
//! the usual ghost-cell reading for time-varying data); where it prescribes neither, the upwind
//! difference is zero (a first-order upwind value at that particle).

use crate::boundary::{stress_index, Boundary, Component};
use crate::domain::lattice::Lattice;
use crate::material::{Material, MAX_MATERIALS, VIRT_MATERIAL_BIT};
use crate::Real;
use crate::error::Set;

/// The limiter function `phi(r)` of the half-step values (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Limiter {
    /// No limiter (`phi = 1`): the paper's scheme, two-step Lax-Wendroff, bit for bit.
    #[default]
    None,
    /// Minmod, `phi = max(0, min(1, r))`: the most dissipative TVD limiter.
    Minmod,
    /// Van Leer's, `phi = (r + |r|) / (1 + |r|)`.
    VanLeer,
    /// Monotonised central, `phi = max(0, min(2 r, (1 + r) / 2, 2))`.
    Mc,
    /// Roe's superbee, `phi = max(0, min(2 r, 1), min(r, 2))`: the least dissipative TVD limiter.
    Superbee,
    /// The project's recommended scheme (`limiter = "monotone"`): superbee on the longitudinal
    /// waves (the sharpest fronts at small Courant numbers), MC on the shear waves (superbee's
    /// compression there left extrema of 1.2 % in a 2D plane wave, MC 0.8 %).
    Monotone,
    /// `limiter = "smooth"`, the default of TSPH case files ([`Limiter::DEFAULT`]): within one
    /// lattice spacing of a detected jump superbee in its Courant-number form
    /// ([`courant_superbee`]) on longitudinal waves and MC on shear waves; elsewhere the
    /// third-order value (`phi = (2 - nu) / 3 + (1 + nu) / 3 r`) clipped to Sweby's region
    /// (`0 <= phi <= min(2 r, 2)`), and left unlimited at a smooth extremum (three second
    /// differences of one sign, the middle one at most [`CURVATURE_RATIO`] times either
    /// neighbour's: Colella and Sekora's test, loosened). Differences beyond a face are the mirror
    /// images of those inside (so a face is no jump). Measured (docs/shock-capturing.md): no energy
    /// gained by freely ringing bodies (1D, 2D 21 x 21 and 3D 21^3 to 152 ms after the load; at
    /// most 2.8 % lost), no overshoot on the bars' fronts, L1 of the paper's bar at most 0.026 from
    /// C = 0.15 and first order under refinement, Ricker peaks within 1 % at 40 points per
    /// wavelength.
    Smooth,
}

impl Limiter {
    /// The superbee / MC scheme (`limiter = "monotone"` in case files; the default before issue 25).
    pub const MONOTONE: Limiter = Limiter::Monotone;
    /// The default of TSPH case files without `[scheme] limiter` (and `limiter = "default"`):
    /// [`Limiter::Smooth`].
    pub const DEFAULT: Limiter = Limiter::Smooth;

    /// The limiter applied to wave family `fam` (0 longitudinal, 1 shear).
    #[inline(always)]
    pub fn for_wave(self, fam: usize) -> Limiter {
        match (self, fam) {
            (Limiter::Monotone | Limiter::Smooth, 0) => Limiter::Superbee,
            (Limiter::Monotone | Limiter::Smooth, _) => Limiter::Mc,
            (other, _) => other,
        }
    }

    /// `phi(a / b) b`: the limited second-order difference, from the upwind difference `a` and the
    /// local one `b`; zero where they differ in sign (an extremum).
    #[inline(always)]
    pub fn limited<T: Real>(self, a: T, b: T) -> T {
        if self == Limiter::None {
            return b;
        }
        // Signs compared directly: `a * b` underflows to zero for tiny differences.
        if !((a > T::ZERO && b > T::ZERO) || (a < T::ZERO && b < T::ZERO)) {
            return T::ZERO;
        }
        let (aa, ab) = (a.r_abs(), b.r_abs());
        let two = T::of(2.0);
        let m = match self {
            Limiter::None => ab,
            Limiter::Minmod => aa.r_min(ab),
            Limiter::Mc => (two * aa).r_min(two * ab).r_min(T::of(0.5) * (aa + ab)),
            Limiter::Superbee | Limiter::Monotone | Limiter::Smooth => (two * aa).r_min(ab).r_max(aa.r_min(two * ab)),
            // 2 a b / (a + b) for a, b of one sign, as |.| (in this order: no underflow).
            Limiter::VanLeer => two * ab * (aa / (aa + ab)),
        };
        if b > T::ZERO {
            m
        } else {
            -m
        }
    }
}

/// Characteristic differences at one virtual particle: `[sign][k][c]`, sign 0 for `w-` (carried
/// towards `+x_k`), 1 for `w+`; `k` the axis; `c = k` the longitudinal wave, `c != k` the shear
/// wave with velocity component `c`. Each is `dx_k` times the derivative along `k` \[Pa\].
pub type Chars<T, const D: usize> = [[[T; D]; D]; 2];

/// The wave constants of the limiter, computed once per run.
#[derive(Debug, Clone, Copy)]
pub struct Waves<T, const D: usize> {
    /// Longitudinal and shear impedances `rho c` \[Pa s/m\].
    z: [T; 2],
    /// Their inverses.
    inv_z: [T; 2],
    /// `max(0, 1 - nu) / 2` per axis, longitudinal and shear.
    damp: [[T; 2]; D],
    /// The Courant-number constants of [`Limiter::Smooth`] per axis, longitudinal and shear.
    courant: [[Courant<T>; 2]; D],
    /// Lattice spacing per axis \[m\].
    dx: [T; D],
    /// `lambda / M`: the share of a longitudinal stress jump in the other normal stresses.
    lam_over_m: T,
    /// Virtual-particle index stride per axis.
    stride: [usize; D],
    /// Mirror rule at the faces, `[axis][low, high][wave]`: 0 none (upwind), 1 velocity
    /// prescribed (`-`), 2 stress prescribed (`+`).
    mirror: [[[u8; D]; 2]; D],
}

impl<T: Real, const D: usize> Waves<T, D> {
    /// The constants for `material` on `lattice` at time step `dt`.
    pub fn new(material: &Material<T>, lattice: &Lattice<T, D>, boundary: &Boundary<T>, dt: T) -> Self {
        let rho = material.density;
        let m = material.p_modulus(D);
        let g = material.shear_modulus();
        let zp = (m * rho).r_sqrt();
        let zs = (g * rho).r_sqrt();
        let (cp, cs) = (zp / rho, zs / rho);
        let dx = lattice.spacing();
        let half = T::of(0.5);
        let mut damp = [[T::ZERO; 2]; D];
        let mut courant = [[Courant::new(T::ONE); 2]; D];
        for k in 0..D {
            for (w, c) in [cp, cs].into_iter().enumerate() {
                damp[k][w] = half * (T::ONE - c * dt / dx[k]).r_max(T::ZERO);
                courant[k][w] = Courant::new(c * dt / dx[k]);
            }
        }
        let counts = lattice.counts();
        let mut stride = [0usize; D];
        let mut s = 1usize;
        for k in 0..D {
            stride[k] = s;
            s = s.saturating_mul(counts[k].saturating_sub(1));
        }
        let lam_over_m = if D == 1 { T::ZERO } else { material.lame() / m };
        let mut mirror = [[[0u8; D]; 2]; D];
        for cond in boundary.conditions() {
            let k = cond.face.axis as usize;
            let side = cond.face.high as usize;
            let Some(rules) = mirror.get_mut(k).and_then(|m| m.get_mut(side)) else { continue };
            match cond.component {
                Component::Velocity(a) => {
                    if let Some(r) = rules.get_mut(a as usize) {
                        *r = 1;
                    }
                }
                Component::Stress(i) => {
                    for (c, r) in rules.iter_mut().enumerate() {
                        if stress_index(k, c) == i as usize && *r == 0 {
                            *r = 2;
                        }
                    }
                }
                // An absorbing face keeps the upwind rule (no mirror): nothing comes back in.
                Component::Absorbing(_) => {}
                // The body's surface is no face of the box (its axis has no rule).
                Component::Surface | Component::SurfaceShear | Component::SurfaceSlip | Component::SurfaceVelocity(_) | Component::SurfaceAbsorbing(_) => {}
            }
        }
        Waves {
            z: [zp, zs],
            inv_z: [T::ONE / zp, if zs > T::ZERO { T::ONE / zs } else { T::ZERO }],
            damp,
            courant,
            dx,
            lam_over_m,
            stride,
            mirror,
        }
    }

    /// The characteristic differences from the velocity gradient `gv[a][k] = dv_a/dx_k` and the
    /// stress gradients `gs[c][k]`.
    #[inline(always)]
    pub fn chars(&self, gv: &[[T; D]; D], gs: &[[T; D]; 6]) -> Chars<T, D> {
        let mut w = [[[T::ZERO; D]; D]; 2];
        for k in 0..D {
            for c in 0..D {
                let (z, sc) = if c == k { (self.z[0], stress_index(k, k)) } else { (self.z[1], stress_index(k, c)) };
                let ds = gs.get(sc).map_or(T::ZERO, |g| g[k]);
                let zv = z * gv[c][k];
                w[0][k][c] = self.dx[k] * (ds - zv);
                w[1][k][c] = self.dx[k] * (ds + zv);
            }
        }
        w
    }

    /// Edge mask of virtual particle `v`: bit `2 k` set when it has a neighbour at `-x_k`, bit
    /// `2 k + 1` when at `+x_k`.
    pub fn edges(lattice: &Lattice<T, D>, v: usize) -> u8 {
        let m = lattice.multi_index(Set::Virtual, v);
        let n = lattice.counts();
        let mut e = 0u8;
        for k in 0..D {
            if m[k] > 0 {
                e |= 1 << (2 * k);
            }
            if m[k] + 2 < n[k] {
                e |= 1 << (2 * k + 1);
            }
        }
        e
    }

    /// The upwind difference of the wave entering through face `(k, side)`, from the difference
    /// `out` of the wave leaving through it (the mirror rule of the module docs).
    #[inline(always)]
    fn ghost(&self, k: usize, side: usize, c: usize, out: T) -> T {
        match self.mirror.get(k).and_then(|m| m.get(side)).and_then(|r| r.get(c)) {
            Some(1) => -out,
            Some(2) => out,
            _ => T::ZERO,
        }
    }

    /// The correction of virtual particle `v`'s half-step value `u` (the components dimension
    /// `D` uses), from the characteristic differences of all virtual particles.
    #[inline(always)]
    pub fn correct(&self, limiter: Limiter, v: usize, edge_masks: &[u8], chars: &[Chars<T, D>], u: &mut crate::Fields<T>) {
        if limiter == Limiter::Smooth {
            return self.correct_wide(limiter, v, edge_masks, chars, u);
        }
        let edges = edge_masks.get(v).copied().unwrap_or(0);
        let Some(own) = chars.get(v) else { return };
        for k in 0..D {
            let lo = if edges & (1 << (2 * k)) != 0 { v.checked_sub(self.stride[k]).and_then(|j| chars.get(j)) } else { None };
            let hi = if edges & (1 << (2 * k + 1)) != 0 { v.checked_add(self.stride[k]).and_then(|j| chars.get(j)) } else { None };
            self.correct_axis(limiter, k, own, lo, hi, u);
        }
    }

    /// The correction along axis `k` of [`Waves::correct`], from the particle's own
    /// characteristic differences and those of its neighbours at `-x_k` (`lo`) and `+x_k` (`hi`).
    #[inline(always)]
    fn correct_axis(&self, limiter: Limiter, k: usize, own: &Chars<T, D>, lo: Option<&Chars<T, D>>, hi: Option<&Chars<T, D>>, u: &mut crate::Fields<T>) {
        let half = T::of(0.5);
        for c in 0..D {
            let fam = if c == k { 0 } else { 1 };
            let damp = self.damp[k][fam];
            // w-: carried towards +x_k, upwind neighbour at -x_k; s = +1.
            let d0 = own[0][k][c];
            let a0 = lo.map_or_else(|| self.ghost(k, 0, c, own[1][k][c]), |n| n[0][k][c]);
            let lim = limiter.for_wave(fam);
            let dm = -(damp * (d0 - lim.limited(a0, d0)));
            // w+: carried towards -x_k, upwind neighbour at +x_k; s = -1.
            let d1 = own[1][k][c];
            let a1 = hi.map_or_else(|| self.ghost(k, 1, c, own[0][k][c]), |n| n[1][k][c]);
            let dp = damp * (d1 - lim.limited(a1, d1));
            self.add(k, c, fam, half * (dp + dm), half * (dp - dm), u);
        }
    }

    /// Adds the correction of wave family `fam` along axis `k`, component `c`, to `u`: `ds` to
    /// the stress it carries (the longitudinal one's `lambda / M` share to the other normal
    /// stresses), `dv_z / Z` to the velocity.
    #[inline(always)]
    fn add(&self, k: usize, c: usize, fam: usize, ds: T, dv_z: T, u: &mut crate::Fields<T>) {
        let dv = dv_z * self.inv_z[fam];
        if c == k {
            if let Some(x) = u.s.get_mut(stress_index(k, k)) {
                *x += ds;
            }
            if D > 1 {
                let share = self.lam_over_m * ds;
                for t in 0..3 {
                    if t != k {
                        if let Some(x) = u.s.get_mut(t) {
                            *x += share;
                        }
                    }
                }
            }
        } else if let Some(x) = u.s.get_mut(stress_index(k, c)) {
            *x += ds;
        }
        if let Some(x) = u.v.get_mut(c) {
            *x += dv;
        }
    }

    /// [`Waves::correct`] for [`Limiter::Smooth`]: the same characteristic correction, with each
    /// wave's limited difference from five differences along the axis (two on each side; an
    /// absent one counts as zero, the upwind one at a face follows the mirror rule).
    fn correct_wide(&self, limiter: Limiter, v: usize, edge_masks: &[u8], chars: &[Chars<T, D>], u: &mut crate::Fields<T>) {
        let Some(own) = chars.get(v) else { return };
        for k in 0..D {
            let [lo_i, hi_i, lo2_i, hi2_i] = self.wide_neighbours(v, k, edge_masks);
            let get = |j: Option<usize>| j.and_then(|j| chars.get(j));
            self.correct_wide_axis(limiter, k, own, [get(lo_i), get(hi_i), get(lo2_i), get(hi2_i)], false, u);
        }
    }

    /// The neighbours along axis `k` of virtual particle `v` that [`Waves::correct_wide`] reads:
    /// at `-x_k`, `+x_k`, `-2 x_k`, `+2 x_k` (`None` where there is none).
    #[inline(always)]
    fn wide_neighbours(&self, v: usize, k: usize, edge_masks: &[u8]) -> [Option<usize>; 4] {
        let edges = edge_masks.get(v).copied().unwrap_or(0);
        let has = |j: usize, bit: usize| edge_masks.get(j).is_some_and(|e| e & (1 << bit) != 0);
        let s = self.stride.get(k).copied().unwrap_or(0);
        let lo_i = if edges & (1 << (2 * k)) != 0 { v.checked_sub(s) } else { None };
        let hi_i = if edges & (1 << (2 * k + 1)) != 0 { v.checked_add(s) } else { None };
        let lo2 = lo_i.filter(|&j| has(j, 2 * k)).and_then(|j| j.checked_sub(s));
        let hi2 = hi_i.filter(|&j| has(j, 2 * k + 1)).and_then(|j| j.checked_add(s));
        [lo_i, hi_i, lo2, hi2]
    }

    /// The correction along axis `k` of [`Waves::correct_wide`], from the particle's own
    /// characteristic differences and its neighbours' at `-x_k`, `+x_k`, `-2 x_k`, `+2 x_k`.
    #[inline(always)]
    fn correct_wide_axis(&self, limiter: Limiter, k: usize, own: &Chars<T, D>, [lo, hi, lo2, hi2]: [Option<&Chars<T, D>>; 4], interface: bool, u: &mut crate::Fields<T>) {
        let half = T::of(0.5);
        for c in 0..D {
            let fam = if c == k { 0 } else { 1 };
            let damp = self.damp[k][fam];
            let lim = limiter.for_wave(fam);
            // Next to another material superbee keeps its own bounds (`2 r`, 2): the Courant-number
            // bounds hold for a wave carried across the lattice, not for the standing jump of the
            // characteristic variables at an interface (measured: 1.1 % overshoot of the
            // transmitted plateau of the steel -> aluminium bar with them, 0.03 % without).
            let courant = if interface { &self.courant[k][fam].superbee() } else { &self.courant[k][fam] };
            // A difference beyond a face: the mirror image, through that face, of the other wave's
            // difference at the interface as far inside (`side` 0 low, 1 high; the mirror rule of
            // the module docs, zero where the face prescribes neither variable of the wave).
            let far = |n: Option<&Chars<T, D>>, w: usize, side: usize, inner: Option<&Chars<T, D>>| -> T {
                match n {
                    Some(n) => n[w][k][c],
                    None => inner.map_or(T::ZERO, |m| self.ghost(k, side, c, m[1 - w][k][c])),
                }
            };
            // The interfaces mirrored to by each far one: Delta_{I-2} beyond the low face is the
            // mirror of Delta_{I+1} when I is the first interface, of Delta_{I-1} when the second.
            let lo2_in = if lo.is_none() { hi } else { lo };
            let hi2_in = if hi.is_none() { lo } else { hi };
            let own_c = Some(own);
            // A zero difference is its own limited value whatever its neighbours (every branch of
            // `smooth_limited` returns zero for it): no correction, and nothing to read.
            let (d0, d1) = (own[0][k][c], own[1][k][c]);
            if d0 == T::ZERO && d1 == T::ZERO {
                continue;
            }
            // w-: carried towards +x_k, upwind neighbours at -x_k; s = +1.
            let dm = if d0 == T::ZERO {
                T::ZERO
            } else {
                let a0 = lo.map_or_else(|| self.ghost(k, 0, c, d1), |n| n[0][k][c]);
                let l0 = smooth_limited(lim, [far(lo2, 0, 0, lo2_in), a0, d0, far(hi, 0, 1, own_c), far(hi2, 0, 1, hi2_in)], courant);
                -(damp * (d0 - l0))
            };
            // w+: carried towards -x_k, upwind neighbours at +x_k; s = -1.
            let dp = if d1 == T::ZERO {
                T::ZERO
            } else {
                let a1 = hi.map_or_else(|| self.ghost(k, 1, c, d0), |n| n[1][k][c]);
                let l1 = smooth_limited(lim, [far(hi2, 1, 1, hi2_in), a1, d1, far(lo, 1, 0, own_c), far(lo2, 1, 0, lo2_in)], courant);
                damp * (d1 - l1)
            };
            self.add(k, c, fam, half * (dp + dm), half * (dp - dm), u);
        }
    }
}

impl<T: Real, const D: usize> Waves<T, D> {
    /// The characteristic differences `n` of a neighbour of another material (its constants
    /// `of`) re-expressed in this material's variables: the stress and velocity differences it
    /// carries, `dx ds = (w+ + w-) / 2` and `dx Z' dv = (w+ - w-) / 2`, recombined as
    /// `dx (ds -+ Z dv)` with this material's impedance `Z` of each wave family.
    #[inline(always)]
    fn converted(&self, of: &Waves<T, D>, n: &Chars<T, D>) -> Chars<T, D> {
        let half = T::of(0.5);
        let mut w = *n;
        for k in 0..D {
            for c in 0..D {
                let fam = if c == k { 0 } else { 1 };
                let ratio = self.z[fam] * of.inv_z[fam];
                let ds = half * (n[0][k][c] + n[1][k][c]);
                let zdv = half * (n[1][k][c] - n[0][k][c]);
                w[0][k][c] = ds - ratio * zdv;
                w[1][k][c] = ds + ratio * zdv;
            }
        }
        w
    }
}

/// The limiter's wave constants of the virtual particles: one set for a body of one material
/// (`M` false: the one-material step, unchanged, without a look-up), or each particle's own
/// material's (`M` true).
///
/// **At an interface** each virtual particle is corrected in its own material's characteristic
/// variables (its impedance, wave speeds and `lambda / M`): a neighbour across the interface has
/// its differences re-expressed in them ([`Waves`]' conversion: the stress and velocity jumps it
/// carries, recombined with this particle's impedance) before the limiter compares them, so the
/// upwind and local differences are always of one variable.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WavesOf<'a, T, const D: usize, const M: bool> {
    /// The constants of material 0.
    pub(crate) one: &'a Waves<T, D>,
    /// Every material's constants and the virtual particles' material indices (bits
    /// `VIRT_MATERIAL_BIT ..` of the workspace's flags); `None` for one material.
    pub(crate) multi: Option<(&'a [Waves<T, D>; MAX_MATERIALS], &'a [u8])>,
}

impl<'a, T: Real, const D: usize, const M: bool> WavesOf<'a, T, D, M> {
    /// The material index of virtual particle `v` (0 for one material).
    #[inline(always)]
    fn index(flags: &[u8], v: usize) -> usize {
        flags.get(v).map_or(0, |&m| ((m >> VIRT_MATERIAL_BIT) & 7) as usize)
    }

    /// The constants of virtual particle `v`'s material.
    #[inline(always)]
    pub(crate) fn at(&self, v: usize) -> &'a Waves<T, D> {
        match self.multi {
            Some((all, flags)) if M => all.get(Self::index(flags, v)).unwrap_or(self.one),
            _ => self.one,
        }
    }

    /// [`Waves::correct`] with virtual particle `v`'s own material's constants (see the type's
    /// docs for a neighbour across an interface).
    #[inline(always)]
    pub(crate) fn correct(&self, limiter: Limiter, v: usize, edge_masks: &[u8], chars: &[Chars<T, D>], u: &mut crate::Fields<T>) {
        let Some((all, flags)) = self.multi.filter(|_| M) else {
            return self.one.correct(limiter, v, edge_masks, chars, u);
        };
        let iv = Self::index(flags, v);
        let Some(w) = all.get(iv) else { return };
        let Some(own) = chars.get(v) else { return };
        let near = |j: Option<usize>| -> Option<Chars<T, D>> {
            let j = j?;
            let n = chars.get(j)?;
            let ij = Self::index(flags, j);
            let of = all.get(ij)?;
            // Of the same impedances (the same material, or another of equal constants): the
            // differences are already in this particle's variables.
            if ij == iv || of.z == w.z {
                Some(*n)
            } else {
                Some(w.converted(of, n))
            }
        };
        for k in 0..D {
            let [lo_i, hi_i, lo2_i, hi2_i] = w.wide_neighbours(v, k, edge_masks);
            let (lo, hi) = (near(lo_i), near(hi_i));
            if limiter == Limiter::Smooth {
                let other = |j: Option<usize>| j.is_some_and(|j| Self::index(flags, j) != iv);
                let interface = other(lo_i) || other(hi_i) || other(lo2_i) || other(hi2_i);
                let (lo2, hi2) = (near(lo2_i), near(hi2_i));
                w.correct_wide_axis(limiter, k, own, [lo.as_ref(), hi.as_ref(), lo2.as_ref(), hi2.as_ref()], interface, u);
            } else {
                w.correct_axis(limiter, k, own, lo.as_ref(), hi.as_ref(), u);
            }
        }
    }
}

/// A jump core at an interface: `|Delta_I| > PSI0 (|Delta_{I-1}| + |Delta_{I+1}|)`. On samples
/// of a sinusoid with `N` points per wavelength the ratio is at most `1 / (2 cos(2 pi / N))`
/// (0.53 at `N = 20`, 0.62 at `N = 10`), on a jump smeared over three spacings above 1. The
/// value trades energy against fronts (measured in docs/shock-capturing.md, with the mirrored
/// differences beyond faces: 0.55 gains energy on the free 2D square, 0.6 gains none, 0.62 and
/// above lose more and clip more of a Ricker wavelet at 20 points per wavelength).
pub const PSI0: f64 = 0.6;
/// The smooth-extremum ratio (Colella and Sekora's test, loosened): a smooth extremum's second
/// difference is at most this many times its neighbours'. Measured (docs/shock-capturing.md):
/// 1.25 loses 3.3 % of the free 2D square's energy in 152 ms, 4 loses 2.8 %; no overshoot with
/// either on the bars and the plane wave.
pub const CURVATURE_RATIO: f64 = 4.0;

/// The Courant-number constants of one wave along one axis, for [`smooth_limited`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Courant<T> {
    /// `(2 - nu) / 3` and `(1 + nu) / 3`: the weights of the own and the upwind difference in the
    /// third-order value (`phi(r) = (2 - nu) / 3 + (1 + nu) / 3 r`, exact for cubic data in 1D).
    pub third: [T; 2],
    /// `2 / nu` and `2 / (1 - nu)` (zero where `nu` is 0 or at least 1): the bounds of Sweby's
    /// Courant-number-dependent TVD region, `phi(r) <= 2 r / nu` and `phi(r) <= 2 / (1 - nu)`.
    pub bounds: [T; 2],
}

impl<T: Real> Courant<T> {
    /// The constants at Courant number `nu = c dt / dx` (taken as 1 above 1).
    pub fn new(nu: T) -> Self {
        let nu = nu.r_min(T::ONE).r_max(T::ZERO);
        let (two, three) = (T::of(2.0), T::of(3.0));
        Courant {
            third: [(two - nu) / three, (T::ONE + nu) / three],
            bounds: [if nu > T::ZERO { two / nu } else { T::ZERO }, if nu < T::ONE { two / (T::ONE - nu) } else { T::ZERO }],
        }
    }

    /// The same third-order weights with superbee's own bounds (`2 r` and 2): [`courant_superbee`]
    /// is then superbee.
    pub fn superbee(&self) -> Self {
        Courant { third: self.third, bounds: [T::of(2.0); 2] }
    }
}

/// Superbee in Sweby's Courant-number-dependent TVD region:
/// `phi(r) = max(0, min(2 r / nu, 1), min(r, 2 / (1 - nu)))`, the limited difference `phi(a / b) b`
/// (zero where `a` and `b` differ in sign). It is superbee with the bounds `2 r` and 2 replaced by
/// the ones a 1D scheme at Courant number `nu` allows, which keep it TVD: fronts two to three
/// times sharper than superbee's at small Courant numbers (docs/shock-capturing.md).
#[inline(always)]
pub fn courant_superbee<T: Real>(a: T, b: T, c: &Courant<T>) -> T {
    if !((a > T::ZERO && b > T::ZERO) || (a < T::ZERO && b < T::ZERO)) {
        return T::ZERO;
    }
    let (aa, ab) = (a.r_abs(), b.r_abs());
    let m = (c.bounds[0] * aa).r_min(ab).r_max(aa.r_min(c.bounds[1] * ab));
    if b > T::ZERO {
        m
    } else {
        -m
    }
}

/// The limited difference of [`Limiter::Smooth`] for one wave at one interface `I`, from the
/// differences `d = [Delta_{I-2}, Delta_{I-1}, Delta_I, Delta_{I+1}, Delta_{I+2}]` counted along
/// the wave's direction (`Delta_{I-1}` upwind), `lim` the TVD limiter near jumps (superbee, taken
/// in its Courant-number-dependent form [`courant_superbee`], or MC) and `c` the wave's Courant
/// constants. Away from jump cores: the third-order value clipped to `phi <= min(2 r, 2)`, and the
/// unlimited (Lax-Wendroff) difference at a smooth extremum.
#[inline(always)]
pub fn smooth_limited<T: Real>(lim: Limiter, d: [T; 5], c: &Courant<T>) -> T {
    let [m2, m1, b, p1, _] = d;
    let a = m1;
    let abs = d.map(|x| x.r_abs());
    let psi0 = T::of(PSI0);
    let core = |x: T, l: T, r: T| x > psi0 * (l + r);
    // Within one spacing of a jump core: the TVD limiter.
    if core(abs[2], abs[1], abs[3]) || core(abs[1], abs[0], abs[2]) || core(abs[3], abs[2], abs[4]) {
        return if lim == Limiter::Superbee { courant_superbee(a, b, c) } else { lim.limited(a, b) };
    }
    let two = T::of(2.0);
    let same = (a > T::ZERO && b > T::ZERO) || (a < T::ZERO && b < T::ZERO);
    let third = c.third[0] * b + c.third[1] * a;
    let cap = two * abs[1].r_min(abs[2]);
    if !same || third.r_abs() > cap {
        // Sweby's region would clip the third-order value: keep the unlimited one at a smooth
        // extremum (three second differences of one sign, the middle one at most
        // `CURVATURE_RATIO` times either neighbour's).
        let (dm, d0, dp) = (a - m2, b - a, p1 - b);
        let one_sign = (d0 > T::ZERO && dm > T::ZERO && dp > T::ZERO) || (d0 < T::ZERO && dm < T::ZERO && dp < T::ZERO);
        if one_sign && d0.r_abs() <= T::of(CURVATURE_RATIO) * dm.r_abs().r_min(dp.r_abs()) {
            return b;
        }
        if !same {
            return T::ZERO;
        }
        return if b > T::ZERO { cap } else { -cap };
    }
    third
}
