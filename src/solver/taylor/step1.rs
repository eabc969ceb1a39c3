//! Step 1 (eq. 31-32) at the virtual particles: their values at `t^{n+1/2}` and their sources,
//! from the real particles at `t^n`; in the paper's form ([`plain`]) or with the limited half
//! step ([`limited`], docs/shock-capturing.md).

use super::checks::{max_of, speed2_of};
use super::corrected::{gradients, gradients_lanes, interp_lanes, interp_lanes_loop, interp_one};
use super::rates::{rates, rates_of};
use super::sources::{checked_source, store_source};
use super::walk::{walk, LaneRows, Pass};
use crate::error::{Error, Result, Set};
use crate::exec::Exec;
use crate::limiter::{Chars, Limiter, WavesOf};
use crate::material::{surely_elastic, MaterialOf, Source};
use crate::num::lanes::{Lane, LANES};
use crate::num::Real;
use crate::operator::rows::{GradRows, InterpRows};
use crate::state::{self, Fields, Packed, PackedSource};

/// What step 1 reads: the real particles at `t^n` and the operators to the virtual ones.
pub(super) struct FullStep<'a, T: Real, const D: usize, const N: usize, const E: usize, const M: bool> {
    /// The material of each virtual particle.
    pub(super) mats: MaterialOf<'a, T, M>,
    pub(super) half: T,
    pub(super) dt: T,
    pub(super) step: u64,
    pub(super) interp: &'a InterpRows<T, N, E>,
    pub(super) grad: &'a GradRows<T, D, N, E>,
    pub(super) real: &'a [Packed<T, D>],
    pub(super) real_src: &'a [PackedSource<T, D>],
    pub(super) real_quiet: &'a [u8],
}

impl<T: Real, const D: usize, const N: usize, const E: usize, const M: bool> FullStep<'_, T, D, N, E, M> {
    /// Virtual particle `v` at the half step and its source (eq. 32).
    #[inline(always)]
    pub(super) fn one(&self, v: usize) -> Result<(Fields<T>, Source<T>)> {
        let (mat, moduli, inv_rho) = self.mats.at(v);
        let (mut u, src) = interp_one::<T, _, _, D, N, E>(self.interp, v, self.real, self.real_src);
        let (gv, gs) = gradients(self.grad, v, &u, self.real);
        let rate = rates_of::<T, D>(mat, moduli, inv_rho, &gv, &gs, &src);
        u.add_scaled_in::<D>(self.half, &rate);
        self.finish(u, v).map(|s| (u, s))
    }

    /// Virtual particles `v .. v + LANES` (`v = rows.target`; rows shifted copies of row `v`) as
    /// one lane group: the same operations as [`FullStep::one`] for each, lane by lane.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    pub(super) fn lanes(&self, rows: &LaneRows<'_, T, D>) -> Result<([Fields<T>; LANES], [Source<T>; LANES], bool)> {
        let v = rows.target;
        // A lane group is of one material (`mark_shifted` breaks groups at a change).
        let (mat, moduli, inv_rho) = self.mats.at(v);
        let (mut u, ss, se) = interp_lanes::<T, _, _, D>(&rows.interp, self.real, self.real_src, self.real_quiet)?;
        let (gv, gs) = gradients_lanes(&rows.grad, &u, self.real)?;
        let rate = rates::<T, Lane<T>, D>(mat.young, moduli, inv_rho, &gv, &gs, &ss, se);
        state::add_scaled::<T, Lane<T>, D>(&mut u, Lane::splat(self.half), &rate);
        let mut fs = [Fields::ZERO; LANES];
        let mut srcs = [Source::default(); LANES];
        // Every lane finite and elastic: each lane's check passes and its source is zero.
        let quiet = state::all_finite::<T, D>(&u) && surely_elastic::<T, D>(mat, &u);
        for l in 0..LANES {
            fs[l] = state::lane::<T, D>(&u, l);
            if !quiet {
                srcs[l] = self.finish(fs[l], v + l)?;
            }
        }
        Ok((fs, srcs, quiet))
    }

    /// The paper's half-step value of virtual particle `v` (no source yet) and its
    /// characteristic differences, for the limiter.
    #[inline(always)]
    pub(super) fn one_chars(&self, v: usize, waves: &WavesOf<'_, T, D, M>) -> (Fields<T>, Chars<T, D>) {
        let (mat, moduli, inv_rho) = self.mats.at(v);
        let (mut u, src) = interp_one::<T, _, _, D, N, E>(self.interp, v, self.real, self.real_src);
        let (gv, gs) = gradients(self.grad, v, &u, self.real);
        let rate = rates_of::<T, D>(mat, moduli, inv_rho, &gv, &gs, &src);
        u.add_scaled_in::<D>(self.half, &rate);
        (u, waves.at(v).chars(&gv, &gs))
    }

    /// [`FullStep::one_chars`] for the lane group `v .. v + LANES` (`v = rows.target`): per lane
    /// the scalar path's operations.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    pub(super) fn lanes_chars(&self, rows: &LaneRows<'_, T, D>, waves: &WavesOf<'_, T, D, M>) -> Result<([Fields<T>; LANES], [Chars<T, D>; LANES])> {
        let (mat, moduli, inv_rho) = self.mats.at(rows.target);
        let waves = waves.at(rows.target);
        let (mut u, ss, se) = interp_lanes_loop::<T, _, _, D>(&rows.interp, self.real, self.real_src, self.real_quiet)?;
        let (gv, gs) = gradients_lanes(&rows.grad, &u, self.real)?;
        let rate = rates::<T, Lane<T>, D>(mat.young, moduli, inv_rho, &gv, &gs, &ss, se);
        state::add_scaled::<T, Lane<T>, D>(&mut u, Lane::splat(self.half), &rate);
        let mut fs = [Fields::ZERO; LANES];
        let mut cs = [[[[T::ZERO; D]; D]; 2]; LANES];
        for l in 0..LANES {
            fs[l] = state::lane::<T, D>(&u, l);
            let mut gvl = [[T::ZERO; D]; D];
            let mut gsl = [[T::ZERO; D]; 6];
            for a in 0..D {
                for k in 0..D {
                    gvl[a][k] = gv[a][k].0[l];
                }
            }
            for c in 0..6 {
                for k in 0..D {
                    gsl[c][k] = gs[c][k].0[l];
                }
            }
            cs[l] = waves.chars(&gvl, &gsl);
        }
        Ok((fs, cs))
    }

    /// The finiteness check of virtual particle `v`'s new values, then its source.
    #[inline(always)]
    pub(super) fn finish(&self, u: Fields<T>, v: usize) -> Result<Source<T>> {
        let (mat, moduli, _) = self.mats.at(v);
        checked_source::<T, D>(mat, moduli, &u, self.dt, self.step, Set::Virtual, v)
    }
}

/// The pass of [`plain`] over one range: the virtual particles' values, sources and zero flags
/// of the range, and the largest squared speed so far.
struct Plain<'s, 'a, T: Real, const D: usize, const N: usize, const E: usize, const M: bool> {
    full: &'s FullStep<'a, T, D, N, E, M>,
    vs: &'s mut [Packed<T, D>],
    ss: &'s mut [PackedSource<T, D>],
    qs: &'s mut [u8],
    speed2: T,
}

impl<'a, T: Real, const D: usize, const N: usize, const E: usize, const M: bool> Pass<'a, T, D> for Plain<'_, 'a, T, D, N, E, M> {
    #[inline(always)]
    fn eligible(&self, _: usize) -> bool {
        true
    }

    #[inline(always)]
    fn lanes(&mut self, k: usize, rows: &LaneRows<'a, T, D>) -> Result<()> {
        let Plain { full, vs, ss, qs, speed2 } = self;
        let (us, srcs, quiet) = full.lanes(rows)?;
        for (l, (u, src)) in us.iter().zip(srcs.iter()).enumerate() {
            if let (Some(vslot), Some(sslot), Some(q)) = (vs.get_mut(k + l), ss.get_mut(k + l), qs.get_mut(k + l)) {
                *vslot = Packed::pack(u);
                store_source(sslot, q, src, quiet);
            }
            *speed2 = speed2.r_max(speed2_of::<T, D>(u));
        }
        Ok(())
    }

    #[inline(always)]
    fn one(&mut self, k: usize, v: usize) -> Result<bool> {
        let Plain { full, vs, ss, qs, speed2 } = self;
        let (u, src) = full.one(v)?;
        if let (Some(vslot), Some(sslot), Some(q)) = (vs.get_mut(k), ss.get_mut(k), qs.get_mut(k)) {
            *vslot = Packed::pack(&u);
            store_source(sslot, q, &src, false);
        }
        *speed2 = speed2.r_max(speed2_of::<T, D>(&u));
        Ok(true)
    }
}

/// Step 1 of the paper's scheme: every virtual particle's half-step value and source (eq. 32),
/// with its finiteness check; returns the largest squared speed.
pub(super) fn plain<T: Real, X: Exec, const D: usize, const N: usize, const E: usize, const M: bool>(
    exec: &X,
    full: &FullStep<'_, T, D, N, E, M>,
    shift: &[u8],
    (virt, virt_src, virt_quiet): (&mut [Packed<T, D>], &mut [PackedSource<T, D>], &mut [u8]),
) -> Result<T> {
    exec.run(
        (virt, (virt_src, virt_quiet)),
        |off, (vs, (ss, qs))| {
            let n = vs.len().min(ss.len()).min(qs.len());
            let mut pass = Plain { full, vs, ss, qs, speed2: T::ZERO };
            walk(&mut pass, off, n, (shift, 1), (full.interp, full.grad))?;
            Ok(pass.speed2)
        },
        max_of,
    )
}

/// The first pass of [`limited`] over one range: the virtual particles' values (the paper's, not
/// yet limited) and characteristic differences of the range.
struct Characteristics<'s, 'a, T: Real, const D: usize, const N: usize, const E: usize, const M: bool> {
    full: &'s FullStep<'a, T, D, N, E, M>,
    waves: &'s WavesOf<'s, T, D, M>,
    vs: &'s mut [Packed<T, D>],
    cs: &'s mut [Chars<T, D>],
}

impl<'a, T: Real, const D: usize, const N: usize, const E: usize, const M: bool> Pass<'a, T, D> for Characteristics<'_, 'a, T, D, N, E, M> {
    #[inline(always)]
    fn eligible(&self, _: usize) -> bool {
        true
    }

    #[inline(always)]
    fn lanes(&mut self, k: usize, rows: &LaneRows<'a, T, D>) -> Result<()> {
        let Characteristics { full, waves, vs, cs } = self;
        let (us, ws) = full.lanes_chars(rows, waves)?;
        for l in 0..LANES {
            if let (Some(a), Some(b), Some(u), Some(w)) = (vs.get_mut(k + l), cs.get_mut(k + l), us.get(l), ws.get(l)) {
                *a = Packed::pack(u);
                *b = *w;
            }
        }
        Ok(())
    }

    #[inline(always)]
    fn one(&mut self, k: usize, v: usize) -> Result<bool> {
        let Characteristics { full, waves, vs, cs } = self;
        let (u, w) = full.one_chars(v, waves);
        if let (Some(a), Some(b)) = (vs.get_mut(k), cs.get_mut(k)) {
            *a = Packed::pack(&u);
            *b = w;
        }
        Ok(true)
    }
}

/// Step 1 with the limited half step: the paper's half-step values and their characteristic
/// differences (into `chars`), then the limited values (`edges`: each particle's faces) and
/// their sources from the limited values; returns the largest squared speed.
#[allow(clippy::too_many_arguments)]
pub(super) fn limited<T: Real, X: Exec, const D: usize, const N: usize, const E: usize, const M: bool>(
    exec: &X,
    full: &FullStep<'_, T, D, N, E, M>,
    shift: &[u8],
    (waves, limiter): (&WavesOf<'_, T, D, M>, Limiter),
    chars: &mut [Chars<T, D>],
    edges: &[u8],
    (virt, virt_src, virt_quiet): (&mut [Packed<T, D>], &mut [PackedSource<T, D>], &mut [u8]),
) -> Result<T> {
    let nv = virt.len();
    let capacity = chars.len();
    // The paper's half-step values and their characteristic differences ...
    let chars = chars.get_mut(..nv).ok_or(Error::Capacity { what: "limiter particles", needed: nv, capacity })?;
    exec.run(
        (&mut *virt, &mut *chars),
        |off, (vs, cs)| {
            let n = vs.len().min(cs.len());
            walk(&mut Characteristics { full, waves, vs, cs }, off, n, (shift, 1), (full.interp, full.grad))
        },
        |_, _| (),
    )?;
    // ... then limited, and their sources from the limited values.
    let (chars, (mats, dt, step)) = (&*chars, (full.mats, full.dt, full.step));
    exec.run(
        (virt, (virt_src, virt_quiet)),
        |off, (vs, (ss, qs))| {
            let mut speed2 = T::ZERO;
            for (k, ((p, s), q)) in vs.iter_mut().zip(ss.iter_mut()).zip(qs.iter_mut()).enumerate() {
                let v = off + k;
                let mut u = p.unpack();
                waves.correct(limiter, v, edges, chars, &mut u);
                *p = Packed::pack(&u);
                let (mat, moduli, _) = mats.at(v);
                store_source(s, q, &checked_source::<T, D>(mat, moduli, &u, dt, step, Set::Virtual, v)?, false);
                speed2 = speed2.r_max(speed2_of::<T, D>(&u));
            }
            Ok(speed2)
        },
        max_of,
    )
}
