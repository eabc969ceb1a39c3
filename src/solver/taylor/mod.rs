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
//! Everything here is private to the crate; [`Solver::step`](crate::Solver::step) and
//! [`Solver::step_with`](crate::Solver::step_with) call `step`, which runs the two steps below
//! in order. One file per stage:
//!
//! | equation | what | where (file: function) |
//! | --- | --- | --- |
//! | eq. 31-32, step 1 | half-step value of one virtual particle and its source | `step1.rs`: `FullStep::one` (`FullStep`: what step 1 reads), the pass `plain` |
//! | eq. 31-32, step 1 | the same for a lane group of shifted rows | `step1.rs`: `FullStep::lanes`; the group's rows from `walk.rs`: `LaneRows::next` (looked up once per run of groups), the groups chosen by `walk` over `Workspace::shift` (set by `mark_shifted`) |
//! | eq. 31-32 + limiter | the paper's half-step value and its characteristic differences, then limited | `step1.rs`: `FullStep::one_chars`, `FullStep::lanes_chars`, the pass `limited`, then [`crate::limiter::Waves`] |
//! | eq. 33-34, step 2 | rate and own value of one real particle from the virtual ones | `step2.rs`: `HalfStep::rate` (`HalfStep`: what step 2 reads), `HalfStep::lanes` for a lane group |
//! | eq. 34 | the update `U += dt rate`, boundary data at `t^{n+1}`, new sources | `step2.rs`: `lumped` |
//! | eq. 35-36 | consistent-mass solve (Taylor-Galerkin) | `step2.rs`: `consistent`, then `jacobi` in [`crate::fem`] |
//! | eq. 28 | corrected interpolation of values and sources | `corrected.rs`: `interp_one`, `interp_lanes` (rows of 4: `interp_lanes_fixed`, else `interp_lanes_loop`) |
//! | eq. 29-30 | corrected gradient (difference form) of velocity and in-plane stress | `corrected.rs`: `gradients`, `gradients_lanes` |
//! | eq. 14 | rates `dU/dt` from the gradients and the source | `rates.rs`: `rates` (shared by both paths), `rates_of` |
//! | eq. 2-7 | Perzyna source of a particle | `sources.rs`: `particle_source`, `checked_source`, `sources` (formulas in [`crate::material`]) |
//! | - | finiteness check naming the step, set, particle and field | `checks.rs`: `check`; a lane group first asks `state::all_finite` and `material::surely_elastic` (both true: every check passes and every source is zero) |
//!
//! The problem and its checks are in [`crate::problem`], the storage in [`crate::workspace`],
//! the operators' weights in [`crate::operator`] and [`crate::operator::rows`].

mod checks;
mod corrected;
mod rates;
mod sources;
mod step1;
mod step2;
mod walk;

pub(crate) use sources::sources;
pub(crate) use walk::mark_shifted;

use crate::error::Result;
use crate::exec::Exec;
use crate::limiter::{Limiter, Waves, WavesOf};
use crate::material::{MaterialOf, PerParticle, Props, MAX_MATERIALS, REAL_MATERIAL_BIT, VIRT_MATERIAL_BIT};
use crate::num::Real;
use crate::problem::Problem;
use crate::workspace::{FemWorkspace, Workspace};
use step1::FullStep;
use step2::HalfStep;

/// The two Taylor steps from time `t` (`step` is the number of the step taken): step 1
/// (eq. 31-32) at the first `nv` virtual particles, then step 2 (eq. 33-34) at the first `nr`
/// real ones, in one of three forms (the paper's, the limited half step, the consistent-mass
/// solve, which needs `fem`). Returns the largest squared speed of both sets and the Jacobi
/// iterations (0 without a solve). `M`: particles of several materials, each with its own
/// constants (the workspace's material indices); false compiles the one-material step.
///
/// # Errors
///
/// A non-finite value or an exhausted yield stress, naming the step, the set and the particle;
/// a consistent-mass solve that does not converge.
#[allow(clippy::too_many_arguments)]
pub(crate) fn step<T: Real, X: Exec, const D: usize, const N: usize, const E: usize, const L: usize, const M: bool>(
    problem: &Problem<T, D>,
    ws: &mut Workspace<T, D, N, E, L>,
    fem: Option<&mut FemWorkspace<T, N, E>>,
    (t, step): (T, u64),
    (nr, nv): (usize, usize),
    exec: &X,
) -> Result<(T, u32)> {
    let (dt, mat, boundary, limiter) = (problem.dt, problem.material, &problem.boundary, problem.limiter);
    let moduli = mat.moduli();
    let inv_rho = T::ONE / mat.density;
    let Workspace { r2v, r2v_grad, v2r, v2r_grad, real, real_src, virt, virt_src, real_quiet, virt_quiet, disp, faces, shift, chars, edges } = ws;
    let shift = &*shift;
    // Several materials: every material's constants, each particle's index in `shift`.
    let props: Option<[Props<T>; MAX_MATERIALS]> = M.then(|| core::array::from_fn(|k| Props::of(problem.material_at(k).unwrap_or(&mat))));
    let per = |bit| props.as_ref().map(|props| PerParticle { props, flags: shift, bit });
    let virt_mats = MaterialOf::<T, M> { mat: &mat, moduli: &moduli, inv_rho, multi: per(VIRT_MATERIAL_BIT) };
    let real_mats = MaterialOf::<T, M> { mat: &mat, moduli: &moduli, inv_rho, multi: per(REAL_MATERIAL_BIT) };

    // Step 1 (eq. 32): virtual particles at t^{n+1/2} from the real ones at t^n.
    let full = FullStep { mats: virt_mats, half: T::of(0.5) * dt, dt, step, interp: r2v, grad: r2v_grad, real: &*real, real_src: &*real_src, real_quiet: &*real_quiet };
    let out = (&mut virt[..nv], &mut virt_src[..nv], &mut virt_quiet[..nv]);
    let speed_virt = if limiter == Limiter::None {
        step1::plain(exec, &full, shift, out)?
    } else {
        let waves = Waves::new(&mat, &problem.lattice, boundary, dt);
        let all: Option<[Waves<T, D>; MAX_MATERIALS]> =
            M.then(|| core::array::from_fn(|k| Waves::new(problem.material_at(k).unwrap_or(&mat), &problem.lattice, boundary, dt)));
        let of = WavesOf::<T, D, M> { one: &waves, multi: all.as_ref().map(|a| (a, &shift[..])) };
        step1::limited(exec, &full, shift, (&of, limiter), chars, edges, out)?
    };

    // Step 2 (eq. 34): real particles at t^{n+1} from the virtual ones at t^{n+1/2}. The own
    // value of target i is the interpolation of the virtual values at i, with the boundary
    // data (their mean over the step) on the prescribed components.
    let mean = if limiter == Limiter::None {
        boundary.values(|f| f.mean(t, t + dt))
    } else {
        boundary.values(|f| f.inner_mean(t, t + dt))
    };
    let at = HalfStep { mats: real_mats, lat: &problem.lattice, boundary, mean: &mean, interp: v2r, grad: v2r_grad, virt: &*virt, virt_src: &*virt_src, virt_quiet: &*virt_quiet, faces: &*faces };
    let out = (&mut real[..nr], &mut disp[..nr], &mut real_src[..nr], &mut real_quiet[..nr]);
    let (speed_real, iterations) = match (problem.method.choices().consistent, fem) {
        (Some((tol, max_it)), Some(f)) => step2::consistent(exec, &at, f, &problem.lattice, (t + dt, dt, step), (T::of(tol), max_it), out)?,
        _ => {
            let at_end = boundary.values(|f| f.at(t + dt));
            (step2::lumped(exec, &at, shift, &at_end, (dt, step), out)?, 0)
        }
    };
    Ok((speed_virt.r_max(speed_real), iterations))
}

#[cfg(test)]
mod tests {
    use super::checks::check;
    use super::sources::store_source;
    use super::walk::LaneRows;
    use crate::error::{Error, Set};
    use crate::material::{surely_elastic, Material, Moduli, Source};
    use crate::num::lanes::LANES;
    use crate::operator::rows::{GradRows, InterpRows};
    use crate::state::{self, stress_count, Fields, Packed, PackedSource, Sources};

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
            let u = state::load::<f64, Packed<f64, D>, D>(&f.map(|x| Packed::pack(&x)));
            let each: [Fields<f64>; LANES] = core::array::from_fn(|l| state::lane::<f64, D>(&u, l));
            let scalar_finite = each.iter().all(|x| check(x, stress_count(D), 1, Set::Real, 0).is_ok());
            assert_eq!(state::all_finite::<f64, D>(&u), scalar_finite, "{each:?}");
            *finite += usize::from(scalar_finite);
            if surely_elastic::<f64, D>(mat, &u) {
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
