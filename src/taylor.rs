//! The two-step Taylor scheme on the two particle sets (eq. 19-22 and 31-34).
//!
//! **Step 1** (eq. 31-32), at every virtual particle `I`:
//! `U_I^{n+1/2} = U_I^n + dt/2 (S_I^n - (div F)_I^n)`, where `U_I^n` and `S_I^n` are the corrected
//! interpolations (eq. 28) of the real particles' values and sources at `t^n`, and the divergence
//! uses the corrected gradient (eq. 29-30) of the real values, with `U_I^n` as the target's own
//! value of the difference form.
//!
//! **Step 2** (eq. 33-34), at every real particle `I`:
//! `U_I^{n+1} = U_I^n + dt (S_I^{n+1/2} - (div F)_I^{n+1/2})`, with the interpolations and
//! gradients taken from the virtual particles at `t^{n+1/2}`. The own value of the difference
//! gradient is the interpolation of the virtual values at `t^{n+1/2}`, overwritten by the
//! prescribed boundary values (docs/method.md, "Gradient in difference form"): their mean over the step, which is their
//! value at `t^{n+1/2}` unless a jump falls inside the step ([`crate::TimeFunction::mean`]).
//!
//! The flux of eq. 14 is linear in `U`, so `div F` is formed from the gradients of velocity and
//! stress: `d sigma/dt = D^e : sym(grad v) + S`, `d v/dt = div sigma / rho`. The equivalent
//! viscoplastic strain is carried as one more unknown with zero flux and source `gamma <phi>`, so
//! it goes through the same two steps. Real particles also integrate their displacement,
//! `u^{n+1} = u^n + dt v^{n+1/2}` (Lagrangian kernel: positions never enter the operators).
//!
//! # Where each equation is computed
//!
//! Everything here is private to the crate; [`Solver::step`] and [`Solver::step_with`]
//! ([`crate::solver`]) call `Solver::step_inner`, which runs the two steps below in order.
//!
//! | equation | what | function (this file unless named) |
//! | --- | --- | --- |
//! | eq. 31-32, step 1 | half-step value of one virtual particle and its source | `FullStep::one` (`FullStep`: what step 1 reads) |
//! | eq. 31-32, step 1 | the same for a lane group of shifted rows | `FullStep::lanes`, dispatched by `group` over `Workspace::shift` (set by `mark_shifted`); the group's rows from `LaneRows::next` (looked up once per run of groups) |
//! | eq. 31-32 + limiter | the paper's half-step value and its characteristic differences, then limited | `FullStep::one_chars`, `FullStep::lanes_chars`, then [`crate::limiter::Waves`] |
//! | eq. 33-34, step 2 | rate and own value of one real particle from the virtual ones | `HalfStep::rate` (`HalfStep`: what step 2 reads), `HalfStep::lanes` for a lane group |
//! | eq. 34 | the update `U += dt rate`, boundary data at `t^{n+1}`, new sources | the lumped-mass branch of `Solver::step_inner` |
//! | eq. 35-36 | consistent-mass solve (Taylor-Galerkin) | `jacobi` in [`crate::fem`] |
//! | eq. 28 | corrected interpolation of values and sources | `interp_one`, `interp_lanes` (rows of 4: `interp_lanes_fixed`, else `interp_lanes_loop`) |
//! | eq. 29-30 | corrected gradient (difference form) of velocity and in-plane stress | `gradients`, `gradients_lanes` |
//! | eq. 14 | rates `dU/dt` from the gradients and the source | `Solver::rates` (formulas in `lanes::rates`, shared by both paths) |
//! | eq. 2-7 | Perzyna source of a particle | `particle_source`, `checked_source`, `sources` (formulas in [`crate::material`]) |
//! | - | finiteness check naming the step, set, particle and field | `check`; a lane group first asks `lanes::all_finite` and `lanes::surely_elastic` (both true: every check passes and every source is zero) |
//!
//! The problem and its checks are in [`crate::problem`], the storage in [`crate::workspace`],
//! the operators' weights in [`crate::operator`] and [`crate::rows`].

use crate::boundary::Boundary;
use crate::error::{Error, Result, Set};
use crate::exec::Exec;
use crate::fem::jacobi;
use crate::lanes::{self, Lane, LANES};
use crate::limiter::{Chars, Limiter, Waves};
use crate::material::{Exhausted, Material, Moduli, Source};
use crate::rows::{GradRows, InterpRows, Row};
use crate::state::{stress_count, Fields, Packed, PackedSource, Sources, Unknowns};
use crate::solver::next_step;
use crate::Real;

pub use crate::problem::{Kernel, Method, Problem};
pub use crate::solver::{Energy, Solver, StepReport};
pub use crate::workspace::{FemWorkspace, Workspace};

/// Stress components whose gradient enters `div sigma` (both indices in-plane).
fn in_plane(d: usize) -> &'static [usize] {
    match d {
        1 => &[0],
        2 => &[0, 1, 3],
        _ => &[0, 1, 2, 3, 4, 5],
    }
}

impl<'w, T: Real, const D: usize, const N: usize, const E: usize, const L: usize> Solver<'w, T, D, N, E, L> {
    /// Rates `dU/dt` from the velocity gradient `gv`, the stress gradients `gs` and the source.
    #[inline(always)]
    fn rates(
        mat: &Material<T>,
        m: &Moduli<T>,
        inv_rho: T,
        gv: &[[T; D]; D],
        gs: &[[T; D]; 6],
        src: &Source<T>,
    ) -> Fields<T> {
        lanes::rates::<T, T, D>(mat.young, m, inv_rho, gv, gs, &src.stress, src.evp)
    }

    /// The two Taylor steps of [`Solver::step_with`] (its failure latch aside): step 1 (eq. 31-32)
    /// at the virtual particles, then step 2 (eq. 33-34) at the real ones, in one of three forms
    /// (the paper's, the limited half step, the consistent-mass solve).
    pub(crate) fn step_inner<X: Exec>(&mut self, exec: &X) -> Result<StepReport<T>> {
        let dt = self.problem.dt;
        let half = T::of(0.5) * dt;
        let t = self.time();
        let step = next_step(self.step)?;
        let mat = self.problem.material;
        let ns = stress_count(D);
        let moduli = mat.moduli();
        let inv_rho = T::ONE / mat.density;
        let (nr, nv) = (self.n_real.min(N), self.n_virt.min(N));
        let consistent = match self.problem.method {
            Method::TaylorGalerkin {
                mass:
                    crate::fem::Mass::Consistent {
                        tolerance,
                        max_iterations,
                    },
                ..
            } => Some((tolerance, max_iterations)),
            _ => None,
        };
        let boundary = &self.problem.boundary;
        // The boundary data of the step: their mean over the step for the half-step own values,
        // their values at t^{n+1} for the new state.
        let mean = if self.problem.limiter == Limiter::None {
            boundary.values(|f| f.mean(t, t + dt))
        } else {
            boundary.values(|f| f.inner_mean(t, t + dt))
        };
        let at_end = boundary.values(|f| f.at(t + dt));
        let Workspace {
            r2v,
            r2v_grad,
            v2r,
            v2r_grad,
            real,
            real_src,
            virt,
            virt_src,
            real_quiet,
            virt_quiet,
            disp,
            faces,
            shift,
            chars,
            edges,
        } = &mut *self.ws;

        let limiter = self.problem.limiter;
        // Step 1 (eq. 32): virtual particles at t^{n+1/2} from the real ones at t^n.
        let speed_virt = if limiter != Limiter::None {
            let waves = Waves::new(&mat, &self.problem.lattice, &self.problem.boundary, dt);
            let (real, real_src, real_quiet, shift) = (&*real, &*real_src, &*real_quiet, &*shift);
            let full = FullStep {
                mat: &mat,
                moduli: &moduli,
                inv_rho,
                half,
                dt,
                step,
                interp: r2v,
                grad: r2v_grad,
                real,
                real_src,
                real_quiet,
            };
            // The paper's half-step values and their characteristic differences ...
            let chars = chars.get_mut(..nv).ok_or(Error::Capacity { what: "limiter particles", needed: nv, capacity: L })?;
            exec.run(
                (&mut virt[..nv], &mut *chars),
                |off, (vs, cs)| {
                    let n = vs.len().min(cs.len());
                    let mut k = 0;
                    let mut last = None;
                    while k < n {
                        let v = off + k;
                        if k + LANES <= n && group(shift, v, 1) {
                            let rows = LaneRows::next(&mut last, v, shift, 1, full.interp, full.grad);
                            let (us, ws) = full.lanes_chars(&rows, &waves)?;
                            for l in 0..LANES {
                                if let (Some(a), Some(b), Some(u), Some(w)) = (vs.get_mut(k + l), cs.get_mut(k + l), us.get(l), ws.get(l)) {
                                    *a = Packed::pack(u);
                                    *b = *w;
                                }
                            }
                            k += LANES;
                            continue;
                        }
                        let (u, w) = full.one_chars(v, &waves);
                        if let (Some(a), Some(b)) = (vs.get_mut(k), cs.get_mut(k)) {
                            *a = Packed::pack(&u);
                            *b = w;
                        }
                        k += 1;
                    }
                    Ok(())
                },
                |_, _| (),
            )?;
            // ... then limited, and their sources from the limited values.
            let (chars, edges) = (&*chars, &*edges);
            exec.run(
                (&mut virt[..nv], (&mut virt_src[..nv], &mut virt_quiet[..nv])),
                |off, (vs, (ss, qs))| {
                    let mut speed2 = T::ZERO;
                    for (k, ((p, s), q)) in vs.iter_mut().zip(ss.iter_mut()).zip(qs.iter_mut()).enumerate() {
                        let v = off + k;
                        let mut u = p.unpack();
                        waves.correct(limiter, v, edges, chars, &mut u);
                        *p = Packed::pack(&u);
                        store_source(s, q, &checked_source::<T, D>(&mat, &moduli, &u, dt, step, Set::Virtual, v)?, false);
                        speed2 = speed2.r_max(speed2_of::<T, D>(&u));
                    }
                    Ok(speed2)
                },
                max_of,
            )?
        } else {
            let (real, real_src, real_quiet, shift) = (&*real, &*real_src, &*real_quiet, &*shift);
            let full = FullStep {
                mat: &mat,
                moduli: &moduli,
                inv_rho,
                half,
                dt,
                step,
                interp: r2v,
                grad: r2v_grad,
                real,
                real_src,
                real_quiet,
            };
            exec.run(
                (&mut virt[..nv], (&mut virt_src[..nv], &mut virt_quiet[..nv])),
                |off, (vs, (ss, qs))| {
                    let mut speed2 = T::ZERO;
                    let n = vs.len().min(ss.len()).min(qs.len());
                    let mut k = 0;
                    let mut last = None;
                    while k < n {
                        let v = off + k;
                        if k + LANES <= n && group(shift, v, 1) {
                            let rows = LaneRows::next(&mut last, v, shift, 1, full.interp, full.grad);
                            let (us, srcs, quiet) = full.lanes(&rows)?;
                            for (l, (u, src)) in us.iter().zip(srcs.iter()).enumerate() {
                                if let (Some(vslot), Some(sslot), Some(q)) = (vs.get_mut(k + l), ss.get_mut(k + l), qs.get_mut(k + l)) {
                                    *vslot = Packed::pack(u);
                                    store_source(sslot, q, src, quiet);
                                }
                                speed2 = speed2.r_max(speed2_of::<T, D>(u));
                            }
                            k += LANES;
                            continue;
                        }
                        let (u, src) = full.one(v)?;
                        if let (Some(vslot), Some(sslot), Some(q)) = (vs.get_mut(k), ss.get_mut(k), qs.get_mut(k)) {
                            *vslot = Packed::pack(&u);
                            store_source(sslot, q, &src, false);
                        }
                        speed2 = speed2.r_max(speed2_of::<T, D>(&u));
                        k += 1;
                    }
                    Ok(speed2)
                },
                max_of,
            )?
        };

        // Step 2 (eq. 34): real particles at t^{n+1} from the virtual ones at t^{n+1/2}. The own
        // value of target i is the interpolation of the virtual values at i, with the boundary
        // data (their mean over the step) on the prescribed components.
        let at = HalfStep {
            mat: &mat,
            moduli: &moduli,
            inv_rho,
            boundary,
            mean: &mean,
            interp: v2r,
            grad: v2r_grad,
            virt: &*virt,
            virt_src: &*virt_src,
            virt_quiet: &*virt_quiet,
            faces: &*faces,
        };
        let faces = at.faces;
        let shift = &*shift;
        let rate_at = |i: usize| at.rate(i);
        let lat = self.problem.lattice;
        let mut iterations = 0;
        let speed_real = match (consistent, self.fem.as_deref_mut()) {
            // Consistent mass: the lumped increment is the right-hand side of the mass solve;
            // the boundary data and the sources follow the solve.
            (Some((tol, max_it)), Some(f)) => {
                exec.run(
                    (&mut f.rhs[..nr], &mut disp[..nr]),
                    |off, (rs, ds)| {
                        for (k, (r, u)) in rs.iter_mut().zip(ds.iter_mut()).enumerate() {
                            let (rate, own) = rate_at(off + k);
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
                iterations = jacobi(f, &mut real[..nr], boundary, &lat, t + dt, ns, T::of(tol), max_it, step)?;
                boundary.apply_packed(&lat, t + dt, &mut real[..nr]);
                sources::<T, D, X>(exec, &mat, &moduli, &real[..nr], (&mut real_src[..nr], &mut real_quiet[..nr]), dt, step, true)?
            }
            // Lumped mass (TSPH, lumped Taylor-Galerkin): the update, the boundary data at
            // t^{n+1} and the new state's sources in one pass, particle by particle.
            _ => exec.run(
                (&mut real[..nr], &mut disp[..nr], (&mut real_src[..nr], &mut real_quiet[..nr])),
                |off, (fs, ds, (ss, qs))| {
                    let mut speed2 = T::ZERO;
                    let n = fs.len().min(ds.len()).min(ss.len()).min(qs.len());
                    let mut k = 0;
                    let mut last = None;
                    while k < n {
                        let i = off + k;
                        let interior = faces.get(i..i + LANES).is_some_and(|f| f.iter().all(|&m| m == 0));
                        if k + LANES <= n && interior && group(shift, i, 2) {
                            let rows = LaneRows::next(&mut last, i, shift, 2, at.interp, at.grad);
                            let (rate, own) = at.lanes(&rows)?;
                            let Some(Ok(cur)) = fs.get(k..k + LANES).map(<&[Packed<T, D>; LANES]>::try_from) else {
                                return Err(lane_error());
                            };
                            let mut f = lanes::load::<T, Packed<T, D>, D>(cur);
                            lanes::add_scaled::<T, Lane<T>, D>(&mut f, Lane::splat(dt), &rate);
                            // Every lane finite and elastic: each lane's check passes and its
                            // source is zero.
                            let quiet = lanes::all_finite::<T, D>(&f) && lanes::surely_elastic::<T, D>(&mat, &f);
                            for l in 0..LANES {
                                let fl = lanes::lane::<T, D>(&f, l);
                                if let (Some(slot), Some(u)) = (fs.get_mut(k + l), ds.get_mut(k + l)) {
                                    *slot = Packed::pack(&fl);
                                    for c in 0..D {
                                        u[c] += dt * own.v[c].0[l];
                                    }
                                }
                                let src = if quiet {
                                    Source::default()
                                } else {
                                    checked_source::<T, D>(&mat, &moduli, &fl, dt, step, Set::Real, i + l)?
                                };
                                if let (Some(sslot), Some(q)) = (ss.get_mut(k + l), qs.get_mut(k + l)) {
                                    store_source(sslot, q, &src, quiet);
                                }
                                speed2 = speed2.r_max(speed2_of::<T, D>(&fl));
                            }
                            k += LANES;
                            continue;
                        }
                        let (Some(p), Some(u), Some(sslot), Some(q)) = (fs.get_mut(k), ds.get_mut(k), ss.get_mut(k), qs.get_mut(k)) else {
                            break;
                        };
                        let (rate, own) = rate_at(i);
                        let mut f = p.unpack();
                        f.add_scaled_in::<D>(dt, &rate);
                        for c in 0..D {
                            u[c] += dt * own.v[c];
                        }
                        boundary.apply_faces(faces.get(i).copied().unwrap_or(0), &at_end, &mut f);
                        *p = Packed::pack(&f);
                        store_source(sslot, q, &checked_source::<T, D>(&mat, &moduli, &f, dt, step, Set::Real, i)?, false);
                        speed2 = speed2.r_max(speed2_of::<T, D>(&f));
                        k += 1;
                    }
                    Ok(speed2)
                },
                max_of,
            )?,
        };
        // The step counts as taken only once the new state's sources exist, so that after an
        // error `steps()` still names the last good step.
        self.step = step;
        Ok(StepReport {
            time: self.time(),
            // sqrt is monotone and correctly rounded: the square root of the largest square is
            // the largest speed.
            max_speed: speed_virt.r_max(speed_real).r_sqrt(),
            iterations,
        })
    }
}

/// What step 2 reads: the virtual particles at the half step and the operators to the real ones.
struct HalfStep<'a, T: Real, const D: usize, const N: usize, const E: usize> {
    mat: &'a Material<T>,
    moduli: &'a Moduli<T>,
    inv_rho: T,
    boundary: &'a Boundary<T>,
    mean: &'a [T; crate::boundary::MAX_CONDITIONS],
    interp: &'a InterpRows<T, N, E>,
    grad: &'a GradRows<T, D, N, E>,
    virt: &'a [Packed<T, D>],
    virt_src: &'a [PackedSource<T, D>],
    virt_quiet: &'a [u8],
    faces: &'a [u32],
}

impl<T: Real, const D: usize, const N: usize, const E: usize> HalfStep<'_, T, D, N, E> {
    /// The rates `dU/dt` at real particle `i` at the half step, and its own value there: the
    /// interpolation of the virtual values, with the boundary data (their mean over the step)
    /// on the prescribed components.
    #[inline(always)]
    fn rate(&self, i: usize) -> (Fields<T>, Fields<T>) {
        let (mut own, src) = interp_one::<T, _, _, D, N, E>(self.interp, i, self.virt, self.virt_src);
        self.boundary.apply_faces(self.faces.get(i).copied().unwrap_or(0), self.mean, &mut own);
        let (gv, gs) = gradients(self.grad, i, &own, self.virt);
        (Solver::<T, D, N, E>::rates(self.mat, self.moduli, self.inv_rho, &gv, &gs, &src), own)
    }
}

impl<T: Real, const D: usize, const N: usize, const E: usize> HalfStep<'_, T, D, N, E> {
    /// [`HalfStep::rate`] for the lane group `i .. i + LANES` of real particles whose rows are
    /// shifted copies of row `i` and which lie on no face (no boundary data).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn lanes(&self, rows: &LaneRows<'_, T, D>) -> Result<(Fields<Lane<T>>, Fields<Lane<T>>)> {
        let (own, ss, se) = interp_lanes::<T, _, _, D>(&rows.interp, self.virt, self.virt_src, self.virt_quiet)?;
        let (gv, gs) = gradients_lanes(&rows.grad, &own, self.virt)?;
        Ok((lanes::rates::<T, Lane<T>, D>(self.mat.young, self.moduli, self.inv_rho, &gv, &gs, &ss, se), own))
    }
}

/// What step 1 reads: the real particles at `t^n` and the operators to the virtual ones.
struct FullStep<'a, T: Real, const D: usize, const N: usize, const E: usize> {
    mat: &'a Material<T>,
    moduli: &'a Moduli<T>,
    inv_rho: T,
    half: T,
    dt: T,
    step: u64,
    interp: &'a InterpRows<T, N, E>,
    grad: &'a GradRows<T, D, N, E>,
    real: &'a [Packed<T, D>],
    real_src: &'a [PackedSource<T, D>],
    real_quiet: &'a [u8],
}

impl<T: Real, const D: usize, const N: usize, const E: usize> FullStep<'_, T, D, N, E> {
    /// Virtual particle `v` at the half step and its source (eq. 32).
    #[inline(always)]
    fn one(&self, v: usize) -> Result<(Fields<T>, Source<T>)> {
        let (mut u, src) = interp_one::<T, _, _, D, N, E>(self.interp, v, self.real, self.real_src);
        let (gv, gs) = gradients(self.grad, v, &u, self.real);
        let rate = Solver::<T, D, N, E>::rates(self.mat, self.moduli, self.inv_rho, &gv, &gs, &src);
        u.add_scaled_in::<D>(self.half, &rate);
        self.finish(u, v).map(|s| (u, s))
    }

    /// Virtual particles `v .. v + LANES` (`v = rows.target`; rows shifted copies of row `v`) as
    /// one lane group: the same operations as [`FullStep::one`] for each, lane by lane.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn lanes(&self, rows: &LaneRows<'_, T, D>) -> Result<([Fields<T>; LANES], [Source<T>; LANES], bool)> {
        let v = rows.target;
        let (mut u, ss, se) = interp_lanes::<T, _, _, D>(&rows.interp, self.real, self.real_src, self.real_quiet)?;
        let (gv, gs) = gradients_lanes(&rows.grad, &u, self.real)?;
        let rate = lanes::rates::<T, Lane<T>, D>(self.mat.young, self.moduli, self.inv_rho, &gv, &gs, &ss, se);
        lanes::add_scaled::<T, Lane<T>, D>(&mut u, Lane::splat(self.half), &rate);
        let mut fs = [Fields::ZERO; LANES];
        let mut srcs = [Source::default(); LANES];
        // Every lane finite and elastic: each lane's check passes and its source is zero.
        let quiet = lanes::all_finite::<T, D>(&u) && lanes::surely_elastic::<T, D>(self.mat, &u);
        for l in 0..LANES {
            fs[l] = lanes::lane::<T, D>(&u, l);
            if !quiet {
                srcs[l] = self.finish(fs[l], v + l)?;
            }
        }
        Ok((fs, srcs, quiet))
    }

    /// The paper's half-step value of virtual particle `v` (no source yet) and its
    /// characteristic differences, for the limiter.
    #[inline(always)]
    fn one_chars(&self, v: usize, waves: &Waves<T, D>) -> (Fields<T>, Chars<T, D>) {
        let (mut u, src) = interp_one::<T, _, _, D, N, E>(self.interp, v, self.real, self.real_src);
        let (gv, gs) = gradients(self.grad, v, &u, self.real);
        let rate = Solver::<T, D, N, E>::rates(self.mat, self.moduli, self.inv_rho, &gv, &gs, &src);
        u.add_scaled_in::<D>(self.half, &rate);
        (u, waves.chars(&gv, &gs))
    }

    /// [`FullStep::one_chars`] for the lane group `v .. v + LANES` (`v = rows.target`): per lane
    /// the scalar path's operations.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn lanes_chars(&self, rows: &LaneRows<'_, T, D>, waves: &Waves<T, D>) -> Result<([Fields<T>; LANES], [Chars<T, D>; LANES])> {
        let (mut u, ss, se) = interp_lanes_loop::<T, _, _, D>(&rows.interp, self.real, self.real_src, self.real_quiet)?;
        let (gv, gs) = gradients_lanes(&rows.grad, &u, self.real)?;
        let rate = lanes::rates::<T, Lane<T>, D>(self.mat.young, self.moduli, self.inv_rho, &gv, &gs, &ss, se);
        lanes::add_scaled::<T, Lane<T>, D>(&mut u, Lane::splat(self.half), &rate);
        let mut fs = [Fields::ZERO; LANES];
        let mut cs = [[[[T::ZERO; D]; D]; 2]; LANES];
        for l in 0..LANES {
            fs[l] = lanes::lane::<T, D>(&u, l);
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
    fn finish(&self, u: Fields<T>, v: usize) -> Result<Source<T>> {
        checked_source::<T, D>(self.mat, self.moduli, &u, self.dt, self.step, Set::Virtual, v)
    }
}

/// The two rows (interpolation and gradient) of a lane group's first target.
#[derive(Debug, Clone, Copy)]
struct LaneRows<'a, T: Real, const D: usize> {
    /// The group's first target.
    target: usize,
    interp: Row<'a, T, ()>,
    grad: Row<'a, [T; D], [T; D]>,
}

impl<'a, T: Real, const D: usize> LaneRows<'a, T, D> {
    /// The rows of the lane group at target `t`, recorded in `last` for the next group: the
    /// previous group's (`last`) moved by [`LANES`] when that group began at `t - LANES` and
    /// target `t` is a shifted copy of `t - 1` (`bit` of `shift`; the previous group itself
    /// covers `t - LANES + 1 .. t - 1`); else looked up. Along a run of groups the class is then
    /// looked up once: a row look-up is a chain of dependent loads (class, class end, offsets,
    /// then the particles), which the groups of a small lattice were waiting on.
    #[inline(always)]
    fn next<const N: usize, const E: usize>(
        last: &mut Option<Self>,
        t: usize,
        shift: &[u8],
        bit: u8,
        interp: &'a InterpRows<T, N, E>,
        grad: &'a GradRows<T, D, N, E>,
    ) -> Self {
        let rows = match last {
            Some(p) if p.target.wrapping_add(LANES) == t && shift.get(t).is_some_and(|&m| m & bit != 0) => LaneRows {
                target: t,
                interp: p.interp.moved(LANES as u32),
                grad: p.grad.moved(LANES as u32),
            },
            _ => LaneRows {
                target: t,
                interp: interp.row(t),
                grad: grad.row(t),
            },
        };
        *last = Some(rows);
        rows
    }
}

/// Marks the targets whose rows are shifted copies of the previous target's (`Workspace::shift`).
#[inline]
pub(crate) fn mark_shifted<T: Real, const D: usize, const N: usize, const E: usize, const L: usize>(
    ws: &mut Workspace<T, D, N, E, L>,
    n_real: usize,
    n_virt: usize,
) {
    for (t, m) in ws.shift.iter_mut().take(n_real.max(n_virt)).enumerate() {
        let step1 = t < n_virt && ws.r2v.shifted(t) && ws.r2v_grad.shifted(t);
        let step2 = t < n_real && ws.v2r.shifted(t) && ws.v2r_grad.shifted(t);
        *m = step1 as u8 | (step2 as u8) << 1;
    }
}

/// True when targets `t + 1 .. t + LANES` all have `bit` in `shift`: rows `t .. t + LANES` are
/// then shifted copies of row `t`.
#[inline(always)]
fn group(shift: &[u8], t: usize, bit: u8) -> bool {
    shift.get(t + 1..t + LANES).is_some_and(|s| s.iter().all(|&m| m & bit != 0))
}

/// A lane group reached past its source set: impossible for rows built by the operators (the
/// last lane's indices are entries of its own row), reported rather than computed wrong.
fn lane_error() -> Error {
    Error::Invalid {
        what: "operator rows marked as shifted reach past the source set",
    }
}

/// The particles `j .. j + LANES` of `data`, if there.
#[inline(always)]
fn window<X>(data: &[X], j: usize) -> Result<&[X; LANES]> {
    data.get(j..j + LANES)
        .and_then(|w| <&[X; LANES]>::try_from(w).ok())
        .ok_or_else(lane_error)
}

/// Stores a particle's new source `src` in `slot` and its zero flag in `q` (`known_quiet`: the
/// source is known to be zero). A zero source over a stored zero source (flag set) is not
/// written again: the two differ at most in the signs of their zeros, which no interpolation
/// of the step can see (its sums start from `+0`, and a sum from `+0` never becomes `-0`, so a
/// `+0` or `-0` term leaves it as it is). In an elastic region the step then stores no sources
/// at all, which is memory traffic the large lattices are limited by.
#[inline(always)]
fn store_source<T: Real, const D: usize>(slot: &mut PackedSource<T, D>, q: &mut u8, src: &Source<T>, known_quiet: bool) {
    let p = PackedSource::pack(src);
    let quiet = known_quiet || p.quiet() != 0;
    if !(quiet && *q != 0) {
        *slot = p;
    }
    *q = u8::from(quiet);
}

/// True when the sources of the particles `j .. j + LANES` for every `j` of `js` are all zero
/// (their `quiet` flags, `Workspace::real_quiet`): an interpolation of them is `+0` in every
/// lane, which is what the sum from `+0` of finite weights times `+0` or `-0` gives.
#[inline(always)]
fn sources_silent(quiet: &[u8], js: impl Iterator<Item = usize>) -> Result<bool> {
    let mut all = true;
    for j in js {
        all &= window(quiet, j)?.iter().all(|&q| q != 0);
    }
    Ok(all)
}

/// Interpolation of `data` and of `srcs` (the components dimension `D` uses) by row `i` of `op`.
#[inline(always)]
fn interp_one<T: Real, F: Unknowns<T>, S: Sources<T>, const D: usize, const N: usize, const E: usize>(
    op: &InterpRows<T, N, E>,
    i: usize,
    data: &[F],
    srcs: &[S],
) -> (Fields<T>, Source<T>) {
    let ns = stress_count(D);
    let mut u = Fields::ZERO;
    let mut src = Source::default();
    for (j, wj) in op.row(i).pairs() {
        if let (Some(f), Some(s)) = (data.get(j), srcs.get(j)) {
            lanes::add_scaled_from::<T, F, D>(&mut u, wj, f);
            for (c, d) in src.stress.iter_mut().enumerate().take(ns) {
                *d += wj * s.src_stress_at(c);
            }
            src.evp += wj * s.src_evp();
        }
    }
    (u, src)
}

/// Interpolation of `data` and of `srcs` by `row`, the row of the first target of a lane group
/// (lane `l` reads the sources moved by `l`): per lane the sums of the scalar path, in its order.
#[inline(always)]
#[allow(clippy::type_complexity)]
fn interp_lanes<T: Real, F: Unknowns<T>, S: Sources<T>, const D: usize>(
    row: &Row<'_, T, ()>,
    data: &[F],
    srcs: &[S],
    quiet: &[u8],
) -> Result<(Fields<Lane<T>>, [Lane<T>; 6], Lane<T>)> {
    if let (Ok(off), Ok(w)) = (<&[u32; FIXED]>::try_from(row.offsets), <&[T; FIXED]>::try_from(row.weights)) {
        return interp_lanes_fixed::<T, F, S, D, FIXED>(row.base, off, w, data, srcs, quiet);
    }
    interp_lanes_loop::<T, F, S, D>(row, data, srcs, quiet)
}

/// [`interp_lanes`] as a loop over the row's neighbours, all sums live at once (any row; what
/// the limited scheme's half step uses: the unrolled form ran 2.7 M more instructions there, on
/// the quick specimen, than this loop).
#[inline(always)]
#[allow(clippy::type_complexity)]
fn interp_lanes_loop<T: Real, F: Unknowns<T>, S: Sources<T>, const D: usize>(
    row: &Row<'_, T, ()>,
    data: &[F],
    srcs: &[S],
    quiet: &[u8],
) -> Result<(Fields<Lane<T>>, [Lane<T>; 6], Lane<T>)> {
    let ns = stress_count(D);
    let mut u = lanes::zero::<T, Lane<T>>();
    let z = Lane::splat(T::ZERO);
    let (mut ss, mut se) = ([z; 6], z);
    // Every source read is zero: the source sums stay +0 (see `Workspace::real_quiet`).
    let silent = sources_silent(quiet, row.pairs().map(|(j, _)| j))?;
    for (j, wj) in row.pairs() {
        let f = lanes::load::<T, F, D>(window(data, j)?);
        let wl = Lane::splat(wj);
        lanes::add_scaled::<T, Lane<T>, D>(&mut u, wl, &f);
        if !silent {
            let (sl, el) = lanes::load_sources::<T, S, D>(window(srcs, j)?);
            for (d, x) in ss.iter_mut().zip(sl.iter()).take(ns) {
                *d += wl * *x;
            }
            se += wl * el;
        }
    }
    Ok((u, ss, se))
}

/// Rows of this many neighbours (the interior of a 2D lattice) take the unrolled interpolation
/// of the lane paths (`interp_lanes_fixed`). The gradient has no such form: unrolled the same
/// way it ran more instructions (101.9 M against 96.3 M for the quick specimen, spilling).
const FIXED: usize = 4;

/// One component of the windows `w` (lane `l` from particle `l` of each window).
#[inline(always)]
fn gather<T: Real, X>(w: &[X; LANES], c: impl Fn(&X) -> T) -> Lane<T> {
    Lane(core::array::from_fn(|l| c(&w[l % LANES])))
}

/// [`interp_lanes`] for a row of exactly `K` neighbours (`base + off[p]`, weights `w`), one
/// component at a time: each component's sum is the general path's, term by term in its order
/// (from zero, then neighbour 0, 1, ...), so the bits are the same; what changes is that the
/// neighbour loop is unrolled and one sum is live at a time instead of all of them.
#[inline(always)]
#[allow(clippy::type_complexity)]
fn interp_lanes_fixed<T: Real, F: Unknowns<T>, S: Sources<T>, const D: usize, const K: usize>(
    base: u32,
    off: &[u32; K],
    w: &[T; K],
    data: &[F],
    srcs: &[S],
    quiet: &[u8],
) -> Result<(Fields<Lane<T>>, [Lane<T>; 6], Lane<T>)> {
    let ns = stress_count(D);
    let zf = [F::ZERO; LANES];
    let zs = [S::ZERO; LANES];
    let (mut fw, mut sw) = ([&zf; K], [&zs; K]);
    for p in 0..K {
        let j = base.wrapping_add(off[p]) as usize;
        fw[p] = window(data, j)?;
        sw[p] = window(srcs, j)?;
    }
    let wl: [Lane<T>; K] = core::array::from_fn(|p| Lane::splat(w[p]));
    let z = Lane::splat(T::ZERO);
    let sum = |x: &dyn Fn(usize) -> Lane<T>| {
        let mut a = z;
        for p in 0..K {
            a += wl[p] * x(p);
        }
        a
    };
    let mut u = lanes::zero::<T, Lane<T>>();
    for c in 0..ns {
        u.s[c] = sum(&|p| gather(fw[p], |f| f.stress_at(c)));
    }
    for c in 0..D {
        u.v[c] = sum(&|p| gather(fw[p], |f| f.vel_at(c)));
    }
    u.evp = sum(&|p| gather(fw[p], |f| f.evp_of()));
    let mut ss = [z; 6];
    // Every source read is zero: the source sums stay +0 (see `Workspace::real_quiet`).
    if sources_silent(quiet, off.iter().map(|&o| base.wrapping_add(o) as usize))? {
        return Ok((u, ss, z));
    }
    for c in 0..ns {
        ss[c] = sum(&|p| gather(sw[p], |s| s.src_stress_at(c)));
    }
    let se = sum(&|p| gather(sw[p], |s| s.src_evp()));
    Ok((u, ss, se))
}

/// [`gradients`] for a lane group whose first target's row is `row`, with the own values `own`.
#[inline(always)]
#[allow(clippy::type_complexity)]
fn gradients_lanes<T: Real, F: Unknowns<T>, const D: usize>(
    row: &Row<'_, [T; D], [T; D]>,
    own: &Fields<Lane<T>>,
    data: &[F],
) -> Result<([[Lane<T>; D]; D], [[Lane<T>; D]; 6])> {
    let planes = in_plane(D);
    let o = row.own;
    let z = Lane::splat(T::ZERO);
    let mut gv = [[z; D]; D];
    let mut gs = [[z; D]; 6];
    for k in 0..D {
        let ok = Lane::splat(o[k]);
        for a in 0..D {
            gv[a][k] = ok * own.v[a];
        }
        for &c in planes {
            if let (Some(g), Some(&x)) = (gs.get_mut(c), own.s.get(c)) {
                g[k] = ok * x;
            }
        }
    }
    for (j, wj) in row.pairs() {
        let f = lanes::load::<T, F, D>(window(data, j)?);
        for k in 0..D {
            let wk = Lane::splat(wj[k]);
            for a in 0..D {
                gv[a][k] += wk * f.v[a];
            }
            for &c in planes {
                if let (Some(g), Some(&x)) = (gs.get_mut(c), f.s.get(c)) {
                    g[k] += wk * x;
                }
            }
        }
    }
    Ok((gv, gs))
}

/// The larger of two squared speeds (exact, and the same in any order: the values are finite).
fn max_of<T: Real>(a: T, b: T) -> T {
    a.r_max(b)
}

/// Squared speed of one particle.
#[inline(always)]
fn speed2_of<T: Real, const D: usize>(f: &Fields<T>) -> T {
    let mut s = T::ZERO;
    for k in 0..D {
        s += f.v[k] * f.v[k];
    }
    s
}

/// The Perzyna source of particle `i` of `set` with unknowns `f`; softening to zero is an error
/// naming the particle and the step.
#[inline(always)]
fn particle_source<T: Real, const D: usize>(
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
fn checked_source<T: Real, const D: usize>(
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
pub(crate) fn sources<T: Real, const D: usize, X: Exec>(
    exec: &X,
    mat: &Material<T>,
    moduli: &Moduli<T>,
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

/// The velocity gradient `gv[a][k] = d v_a / d x_k` and the gradients of the in-plane stress
/// components `gs[c][k]` at target `i`, in one pass over its neighbours. Each component is summed
/// in the order of [`crate::operator::GradientOp::apply`]: the own term, then the neighbours in stencil order.
#[inline(always)]
fn gradients<T: Real, F: Unknowns<T>, const D: usize, const N: usize, const E: usize>(
    op: &GradRows<T, D, N, E>,
    i: usize,
    own: &Fields<T>,
    data: &[F],
) -> ([[T; D]; D], [[T; D]; 6]) {
    let planes = in_plane(D);
    let row = op.row(i);
    let o = row.own;
    let mut gv = [[T::ZERO; D]; D];
    let mut gs = [[T::ZERO; D]; 6];
    // `planes` holds stress indices below 6; `get` keeps the loop free of panicking branches.
    for k in 0..D {
        for a in 0..D {
            gv[a][k] = o[k] * own.v[a];
        }
        for &c in planes {
            if let (Some(g), Some(&x)) = (gs.get_mut(c), own.s.get(c)) {
                g[k] = o[k] * x;
            }
        }
    }
    for (j, wj) in row.pairs() {
        if let Some(f) = data.get(j) {
            for k in 0..D {
                for a in 0..D {
                    gv[a][k] += wj[k] * f.vel_at(a);
                }
                for &c in planes {
                    if let Some(g) = gs.get_mut(c) {
                        g[k] += wj[k] * f.stress_at(c);
                    }
                }
            }
        }
    }
    (gv, gs)
}


fn check<T: Real>(f: &Fields<T>, ns: usize, step: u64, set: Set, particle: usize) -> Result<()> {
    use crate::error::Field;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The lane groups' one-test-per-group shortcuts decide as the scalar path does: `all_finite`
    /// is true exactly when every lane passes `check`, and `surely_elastic` is true only when
    /// every lane's Perzyna source is the zero source without an error (expected values: the
    /// scalar functions themselves, on states within a few ulps of the yield surface, at and past
    /// the exhaustion of a softening material, with NaN, infinities, negative zeros).
    #[test]
    fn lane_shortcuts_agree_with_the_scalar_path() {
        use crate::material::{Model, Perzyna};
        let soft = Material {
            density: 2000.0,
            young: 8e7,
            poisson: 0.2,
            model: Model::Perzyna(Perzyna { yield_stress: 4e5, hardening: -8e6, fluidity: 1.0, exponent: 0.0, residual_yield: 0.0 }),
        };
        let elastic = Material { model: Model::Elastic, ..soft };
        let m = soft.moduli();
        // Stress states of the plane-strain layout: a deviatoric direction (sqrt(3 J2) = 1 for
        // k = 1) scaled to F0 (1 + n eps), plus special values.
        let mut states: std::vec::Vec<Fields<f64>> = std::vec::Vec::new();
        for &evp in &[0.0, 0.01, 0.05, 0.06, -0.0] {
            let f0 = 4e5 - 8e6 * evp;
            for n in -6..=6 {
                let k = f0 * (1.0 + f64::from(n) * f64::EPSILON);
                let mut f = Fields::ZERO;
                // sigma_xy alone: sqrt(3 J2) = sqrt(3) |s_xy|.
                f.s[3] = k / 3f64.sqrt();
                f.s[0] = -0.0;
                f.evp = evp;
                states.push(f);
                let mut g = f;
                // Uniaxial in 1D: |sigma| against F0.
                g.s = [k, 0.0, 0.0, 0.0, 0.0, 0.0];
                states.push(g);
            }
        }
        let mut specials = std::vec::Vec::new();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, -0.0, 1e-310] {
            for c in 0..7 {
                let mut f = states[0];
                match c {
                    0..=3 => f.s[c] = bad,
                    4 | 5 => f.v[c - 4] = bad,
                    _ => f.evp = bad,
                }
                specials.push(f);
            }
        }
        states.extend(specials);
        let (mut elastic_groups, mut finite_groups, mut groups) = (0, 0, 0);
        for (a, fa) in states.iter().enumerate() {
            for fb in states.iter().skip(a % 3).step_by(3) {
                let lanes_of = |l: usize| if l.is_multiple_of(2) { *fa } else { *fb };
                let f: [Fields<f64>; LANES] = core::array::from_fn(lanes_of);
                groups += 1;
                for_dims(&f, &soft, &m, &mut elastic_groups, &mut finite_groups);
                let mut e = 0;
                let mut fi = 0;
                for_dims(&f, &elastic, &m, &mut e, &mut fi);
            }
        }
        // Not vacuous: both answers occur.
        assert!(elastic_groups > 0 && elastic_groups < 2 * groups, "{elastic_groups} of {groups}");
        assert!(finite_groups > 0 && finite_groups < 2 * groups, "{finite_groups} of {groups}");
    }

    fn for_dims(f: &[Fields<f64>; LANES], mat: &Material<f64>, m: &Moduli<f64>, elastic: &mut usize, finite: &mut usize) {
        fn one<const D: usize>(f: &[Fields<f64>; LANES], mat: &Material<f64>, m: &Moduli<f64>, elastic: &mut usize, finite: &mut usize) {
            // The lanes as the lane paths hold them: the components of dimension D.
            let u = lanes::load::<f64, Packed<f64, D>, D>(&f.map(|x| Packed::pack(&x)));
            let each: [Fields<f64>; LANES] = core::array::from_fn(|l| lanes::lane::<f64, D>(&u, l));
            let scalar_finite = each.iter().all(|x| check(x, stress_count(D), 1, Set::Real, 0).is_ok());
            assert_eq!(lanes::all_finite::<f64, D>(&u), scalar_finite, "{each:?}");
            *finite += usize::from(scalar_finite);
            if lanes::surely_elastic::<f64, D>(mat, &u) {
                *elastic += 1;
                for x in &each {
                    let src = mat.source_with(m, D, &x.s, x.evp, Some(1e-6));
                    assert_eq!(src, Ok(Source::default()), "{x:?}");
                }
            }
        }
        one::<1>(f, mat, m, elastic, finite);
        one::<2>(f, mat, m, elastic, finite);
    }

    /// `store_source` keeps the invariant the interpolations rely on: a particle whose flag says
    /// "zero source" holds a zero source (of either sign), and any other holds its source, bit
    /// for bit. Expected values: the rule itself (a zero is skipped only over a stored zero).
    #[test]
    fn a_zero_source_is_skipped_only_over_a_stored_zero() {
        let mut nonzero = Source::<f64>::default();
        nonzero.stress[3] = -2.5e3;
        nonzero.evp = 1e-3;
        let mut negzero = Source::<f64>::default();
        negzero.stress[0] = -0.0;
        let packed = |s: &Source<f64>| PackedSource::<f64, 2>::pack(s);
        // Non-zero over non-zero, zero over non-zero: written.
        let (mut slot, mut q) = (packed(&nonzero), 0u8);
        store_source(&mut slot, &mut q, &nonzero, false);
        assert_eq!((slot, q), (packed(&nonzero), 0));
        store_source(&mut slot, &mut q, &Source::default(), true);
        assert_eq!((slot, q), (PackedSource::ZERO, 1));
        // Zero over zero: not written (the stored -0 stays), the flag stays set.
        let (mut slot, mut q) = (packed(&negzero), 1u8);
        store_source(&mut slot, &mut q, &Source::default(), false);
        assert_eq!(q, 1);
        assert!(slot.quiet() == 1 && slot.src_stress_at(0).is_sign_negative(), "{slot:?}");
        // A -0 source is a zero source.
        let (mut slot, mut q) = (packed(&nonzero), 0u8);
        store_source(&mut slot, &mut q, &negzero, false);
        assert_eq!((slot.quiet(), q), (1, 1));
        // Non-zero over a stored zero: written, flag cleared.
        store_source(&mut slot, &mut q, &nonzero, false);
        assert_eq!((slot, q), (packed(&nonzero), 0));
    }

    /// A lane group takes the previous group's rows moved by `LANES` exactly along a run of
    /// shifted targets: it does when the previous group began `LANES` targets earlier and the
    /// target has the step's shift bit, and looks the rows up after a gap, at a class boundary
    /// and when only the other step's bit is set. Expected values: the look-up itself
    /// (`Rows::row`) and, for the reuse, the previous group's rows moved by `LANES`.
    #[test]
    fn a_lane_group_reuses_the_previous_rows_only_along_a_run() {
        // Two runs of 2 LANES targets: neighbours (t, t + 1), then (t, t + 2) with other weights.
        const RUN: usize = 2 * LANES;
        let mut interp = InterpRows::<f64, 16, 64>::new(0.0, ());
        let mut grad = GradRows::<f64, 2, 16, 64>::new([0.0; 2], [0.0; 2]);
        for t in 0..2 * RUN {
            let (second, w) = if t < RUN { (t + 1, [0.5, 0.5]) } else { (t + 2, [0.25, 0.75]) };
            interp.push_entry(t, w[0]).unwrap();
            interp.push_entry(second, w[1]).unwrap();
            interp.end_row(()).unwrap();
            grad.push_entry(t, [w[0], -w[1]]).unwrap();
            grad.push_entry(second, [w[1], w[0]]).unwrap();
            grad.end_row([-w[0], w[1]]).unwrap();
        }
        let mut shift = [0u8; 2 * RUN];
        for (t, m) in shift.iter_mut().enumerate() {
            *m = u8::from(interp.shifted(t) && grad.shifted(t));
        }
        assert!(shift[1..RUN].iter().chain(&shift[RUN + 1..]).all(|&m| m == 1) && shift[0] == 0 && shift[RUN] == 0, "{shift:?}");
        let looked_up = |a: &LaneRows<'_, f64, 2>, t: usize| {
            let (ri, rg) = (interp.row(t), grad.row(t));
            a.target == t
                && (a.interp.base, a.interp.offsets, a.interp.weights) == (ri.base, ri.offsets, ri.weights)
                && (a.grad.base, a.grad.offsets, a.grad.weights, a.grad.own) == (rg.base, rg.offsets, rg.weights, rg.own)
        };
        // Every group of a pass over the targets has its own rows.
        let mut last = None;
        for t in (0..2 * RUN).step_by(LANES) {
            let rows = LaneRows::next(&mut last, t, &shift, 1, &interp, &grad);
            assert!(looked_up(&rows, t), "target {t}: {rows:?}");
        }
        // The reuse happens: a previous group with a base of its own is moved, not looked up.
        let fake = |target: usize| {
            let r = LaneRows::next(&mut None, 0, &shift, 1, &interp, &grad);
            Some(LaneRows { target, interp: r.interp.moved(1000), grad: r.grad.moved(1000) })
        };
        let t = LANES;
        let moved = LaneRows::next(&mut fake(0), t, &shift, 1, &interp, &grad);
        assert_eq!((moved.interp.base, moved.grad.base), (1000 + LANES as u32, 1000 + LANES as u32));
        assert!(!looked_up(&moved, t));
        // A gap of one target, a class boundary, and only the other step's bit: looked up.
        assert!(looked_up(&LaneRows::next(&mut fake(0), t + 1, &shift, 1, &interp, &grad), t + 1));
        assert!(looked_up(&LaneRows::next(&mut fake(RUN - LANES), RUN, &shift, 1, &interp, &grad), RUN));
        let mut other = shift;
        other[t] = 2;
        assert!(looked_up(&LaneRows::next(&mut fake(0), t, &other, 1, &interp, &grad), t));
        // The group is recorded for the next one.
        let mut rec = None;
        let first = LaneRows::next(&mut rec, 0, &shift, 1, &interp, &grad);
        assert_eq!(rec.map(|r| (r.target, r.interp.base)), Some((first.target, first.interp.base)));
    }

    /// The finiteness check names the first bad field and passes finite values (negative zeros,
    /// subnormals and the largest finite values included).
    #[test]
    fn check_names_the_bad_field() {
        use crate::error::Field;
        let mut f = Fields::<f64>::ZERO;
        f.s = [-0.0, f64::MAX, -f64::MAX, 1e-310, 0.0, 0.0];
        f.v = [-0.0, 3.0, -2.0];
        assert_eq!(check(&f, 4, 7, Set::Real, 3), Ok(()));
        let field = |g: &Fields<f64>| match check(g, 4, 7, Set::Virtual, 5) {
            Err(Error::NonFiniteState { step: 7, set: Set::Virtual, particle: 5, field }) => Some(field),
            _ => None,
        };
        let mut g = f;
        g.v[1] = f64::INFINITY;
        assert_eq!(field(&g), Some(Field::Velocity(1)));
        g.s[2] = f64::NAN;
        assert_eq!(field(&g), Some(Field::Stress(2)));
        let mut g = f;
        g.evp = f64::NEG_INFINITY;
        assert_eq!(field(&g), Some(Field::Evp));
        // Components beyond the dimension's stress count are not checked.
        let mut g = f;
        g.s[5] = f64::NAN;
        assert_eq!(check(&g, 4, 7, Set::Real, 3), Ok(()));
    }
}
