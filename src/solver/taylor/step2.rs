//! Step 2 (eq. 33-34) at the real particles: their values at `t^{n+1}` from the virtual
//! particles at `t^{n+1/2}`, the boundary data at `t^{n+1}` and the new sources; with the lumped
//! mass ([`lumped`]: TSPH, lumped Taylor-Galerkin) or the consistent one ([`consistent`]).

use super::checks::{max_of, speed2_of};
use super::corrected::{gradients, gradients_lanes, interp_lanes, interp_one, lane_error};
use super::rates::{rates, rates_of};
use super::sources::{checked_source, sources, store_source};
use super::walk::{walk, LaneRows, Pass};
use crate::boundary::{Boundary, MAX_CONDITIONS};
use crate::domain::lattice::Lattice;
use crate::error::{Result, Set};
use crate::exec::Exec;
use crate::fem::jacobi;
use crate::material::{surely_elastic, MaterialOf, Source};
use crate::num::lanes::{Lane, LANES};
use crate::num::Real;
use crate::operator::rows::{GradRows, InterpRows};
use crate::state::{self, stress_count, Fields, Packed, PackedSource};
use crate::workspace::FemWorkspace;

/// The real particles' slices a step 2 writes: unknowns, displacements, sources, zero flags.
pub(super) type Out<'a, T, const D: usize> = (&'a mut [Packed<T, D>], &'a mut [[T; D]], &'a mut [PackedSource<T, D>], &'a mut [u8]);

/// What step 2 reads: the virtual particles at the half step and the operators to the real ones.
pub(super) struct HalfStep<'a, T: Real, const D: usize, const N: usize, const E: usize, const M: bool> {
    /// The material of each real particle.
    pub(super) mats: MaterialOf<'a, T, M>,
    pub(super) lat: &'a Lattice<T, D>,
    pub(super) boundary: &'a Boundary<T>,
    pub(super) mean: &'a [T; crate::boundary::MAX_CONDITIONS],
    pub(super) interp: &'a InterpRows<T, N, E>,
    pub(super) grad: &'a GradRows<T, D, N, E>,
    pub(super) virt: &'a [Packed<T, D>],
    pub(super) virt_src: &'a [PackedSource<T, D>],
    pub(super) virt_quiet: &'a [u8],
    pub(super) faces: &'a [u32],
}

impl<T: Real, const D: usize, const N: usize, const E: usize, const M: bool> HalfStep<'_, T, D, N, E, M> {
    /// The rates `dU/dt` at real particle `i` at the half step, and its own value there: the
    /// interpolation of the virtual values, with the boundary data (their mean over the step)
    /// on the prescribed components.
    #[inline(always)]
    pub(super) fn rate(&self, i: usize) -> (Fields<T>, Fields<T>) {
        let (mut own, src) = interp_one::<T, _, _, D, N, E>(self.interp, i, self.virt, self.virt_src);
        self.boundary.apply_faces(self.faces.get(i).copied().unwrap_or(0), self.mean, &mut own, self.lat, i);
        let (gv, gs) = gradients(self.grad, i, &own, self.virt);
        let (mat, moduli, inv_rho) = self.mats.at(i);
        (rates_of::<T, D>(mat, moduli, inv_rho, &gv, &gs, &src), own)
    }
}

impl<T: Real, const D: usize, const N: usize, const E: usize, const M: bool> HalfStep<'_, T, D, N, E, M> {
    /// [`HalfStep::rate`] for the lane group `i .. i + LANES` of real particles whose rows are
    /// shifted copies of row `i` and which lie on no face (no boundary data).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    pub(super) fn lanes(&self, rows: &LaneRows<'_, T, D>) -> Result<(Fields<Lane<T>>, Fields<Lane<T>>)> {
        // A lane group is of one material (`mark_shifted` breaks groups at a change).
        let (mat, moduli, inv_rho) = self.mats.at(rows.target);
        let (own, ss, se) = interp_lanes::<T, _, _, D>(&rows.interp, self.virt, self.virt_src, self.virt_quiet)?;
        let (gv, gs) = gradients_lanes(&rows.grad, &own, self.virt)?;
        Ok((rates::<T, Lane<T>, D>(mat.young, moduli, inv_rho, &gv, &gs, &ss, se), own))
    }
}

/// Step 2 with the lumped mass: the update `U += dt rate`, the boundary data at `t^{n+1}`
/// (`at_end`) and the new state's sources in one pass, particle by particle; returns the largest
/// squared speed.
pub(super) fn lumped<T: Real, X: Exec, const D: usize, const N: usize, const E: usize, const M: bool>(
    exec: &X,
    at: &HalfStep<'_, T, D, N, E, M>,
    shift: &[u8],
    at_end: &[T; MAX_CONDITIONS],
    (dt, step): (T, u64),
    (real, disp, real_src, real_quiet): Out<'_, T, D>,
) -> Result<T> {
    exec.run(
        (real, disp, (real_src, real_quiet)),
        |off, (fs, ds, (ss, qs))| {
            let n = fs.len().min(ds.len()).min(ss.len()).min(qs.len());
            let mut pass = Lumped { at, at_end, dt, step, fs, ds, ss, qs, speed2: T::ZERO };
            walk(&mut pass, off, n, (shift, 2), (at.interp, at.grad))?;
            Ok(pass.speed2)
        },
        max_of,
    )
}

/// The pass of [`lumped`] over one range: its inputs, the real particles' unknowns,
/// displacements, sources and zero flags of the range, and the largest squared speed so far.
struct Lumped<'s, 'a, T: Real, const D: usize, const N: usize, const E: usize, const M: bool> {
    at: &'s HalfStep<'a, T, D, N, E, M>,
    at_end: &'s [T; MAX_CONDITIONS],
    dt: T,
    step: u64,
    fs: &'s mut [Packed<T, D>],
    ds: &'s mut [[T; D]],
    ss: &'s mut [PackedSource<T, D>],
    qs: &'s mut [u8],
    speed2: T,
}

impl<'a, T: Real, const D: usize, const N: usize, const E: usize, const M: bool> Pass<'a, T, D> for Lumped<'_, 'a, T, D, N, E, M> {
    /// A lane group lies on no face: no boundary data.
    #[inline(always)]
    fn eligible(&self, i: usize) -> bool {
        self.at.faces.get(i..i + LANES).is_some_and(|f| f.iter().all(|&m| m == 0))
    }

    #[inline(always)]
    fn lanes(&mut self, k: usize, rows: &LaneRows<'a, T, D>) -> Result<()> {
        let (at, (dt, step)) = (self.at, (self.dt, self.step));
        let Lumped { fs, ds, ss, qs, speed2, .. } = self;
        let i = rows.target;
        let (mat, moduli, _) = at.mats.at(i);
        let (rate, own) = at.lanes(rows)?;
        let Some(Ok(cur)) = fs.get(k..k + LANES).map(<&[Packed<T, D>; LANES]>::try_from) else {
            return Err(lane_error());
        };
        let mut f = state::load::<T, Packed<T, D>, D>(cur);
        state::add_scaled::<T, Lane<T>, D>(&mut f, Lane::splat(dt), &rate);
        // Every lane finite and elastic: each lane's check passes and its
        // source is zero.
        let quiet = state::all_finite::<T, D>(&f) && surely_elastic::<T, D>(mat, &f);
        for l in 0..LANES {
            let fl = state::lane::<T, D>(&f, l);
            if let (Some(slot), Some(u)) = (fs.get_mut(k + l), ds.get_mut(k + l)) {
                *slot = Packed::pack(&fl);
                for c in 0..D {
                    u[c] += dt * own.v[c].0[l];
                }
            }
            let src = if quiet {
                Source::default()
            } else {
                checked_source::<T, D>(mat, moduli, &fl, dt, step, Set::Real, i + l)?
            };
            if let (Some(sslot), Some(q)) = (ss.get_mut(k + l), qs.get_mut(k + l)) {
                store_source(sslot, q, &src, quiet);
            }
            *speed2 = speed2.r_max(speed2_of::<T, D>(&fl));
        }
        Ok(())
    }

    #[inline(always)]
    fn one(&mut self, k: usize, i: usize) -> Result<bool> {
        let (at, at_end, (dt, step)) = (self.at, self.at_end, (self.dt, self.step));
        let (boundary, faces) = (at.boundary, at.faces);
        let (mat, moduli, _) = at.mats.at(i);
        let Lumped { fs, ds, ss, qs, speed2, .. } = self;
        let (Some(p), Some(u), Some(sslot), Some(q)) = (fs.get_mut(k), ds.get_mut(k), ss.get_mut(k), qs.get_mut(k)) else {
            return Ok(false);
        };
        let (rate, own) = at.rate(i);
        let mut f = p.unpack();
        f.add_scaled_in::<D>(dt, &rate);
        for c in 0..D {
            u[c] += dt * own.v[c];
        }
        boundary.apply_faces(faces.get(i).copied().unwrap_or(0), at_end, &mut f, at.lat, i);
        *p = Packed::pack(&f);
        store_source(sslot, q, &checked_source::<T, D>(mat, moduli, &f, dt, step, Set::Real, i)?, false);
        *speed2 = speed2.r_max(speed2_of::<T, D>(&f));
        Ok(true)
    }
}

/// Step 2 with the consistent mass (Taylor-Galerkin, eq. 35-36): the lumped increment is the
/// right-hand side of the mass solve (`jacobi`, tolerance `tol`, at most `max_it` iterations);
/// the boundary data at `t1 = t^{n+1}` and the sources follow the solve. Returns the largest
/// squared speed and the iterations.
#[allow(clippy::too_many_arguments)]
pub(super) fn consistent<T: Real, X: Exec, const D: usize, const N: usize, const E: usize, const M: bool>(
    exec: &X,
    at: &HalfStep<'_, T, D, N, E, M>,
    f: &mut FemWorkspace<T, N, E>,
    lat: &Lattice<T, D>,
    (t1, dt, step): (T, T, u64),
    (tol, max_it): (T, u32),
    (real, disp, real_src, real_quiet): Out<'_, T, D>,
) -> Result<(T, u32)> {
    let nr = real.len();
    let rhs = f.rhs.get_mut(..nr).unwrap_or_default();
    exec.run(
        (rhs, disp),
        |off, (rs, ds)| {
            for (k, (r, u)) in rs.iter_mut().zip(ds.iter_mut()).enumerate() {
                let (rate, own) = at.rate(off + k);
                *r = Fields::ZERO;
                r.add_scaled(dt, &rate);
                for c in 0..D {
                    u[c] += dt * own.v[c];
                }
            }
            Ok(())
        },
        |_, _| (),
    )?;
    let iterations = jacobi(f, real, at.boundary, lat, t1, stress_count(D), tol, max_it, step)?;
    at.boundary.apply_packed(lat, t1, real);
    let speed2 = sources::<T, D, X, M>(exec, &at.mats, real, (real_src, real_quiet), dt, step, true)?;
    Ok((speed2, iterations))
}
