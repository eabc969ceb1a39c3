//! The walk over a range of targets written once for every pass of the step: a lane group of
//! [`LANES`] targets where their rows are shifted copies of the first one's (and the pass allows
//! it), else one target; the group's rows looked up once per run of groups ([`LaneRows::next`]).

use crate::error::Result;
use crate::num::lanes::LANES;
use crate::num::Real;
use crate::operator::rows::{GradRows, InterpRows, Row};
use crate::material::{REAL_MATERIAL_BIT, SHIFT_BITS, VIRT_MATERIAL_BIT};
use crate::workspace::Workspace;

/// The two rows (interpolation and gradient) of a lane group's first target.
#[derive(Debug, Clone, Copy)]
pub(super) struct LaneRows<'a, T: Real, const D: usize> {
    /// The group's first target.
    pub(super) target: usize,
    pub(super) interp: Row<'a, T, ()>,
    pub(super) grad: Row<'a, [T; D], [T; D]>,
}

impl<'a, T: Real, const D: usize> LaneRows<'a, T, D> {
    /// The rows of the lane group at target `t`, recorded in `last` for the next group: the
    /// previous group's (`last`) moved by [`LANES`] when that group began at `t - LANES` and
    /// target `t` is a shifted copy of `t - 1` (`bit` of `shift`; the previous group itself
    /// covers `t - LANES + 1 .. t - 1`); else looked up. Along a run of groups the class is then
    /// looked up once: a row look-up is a chain of dependent loads (class, class end, offsets,
    /// then the particles), which the groups of a small lattice were waiting on.
    #[inline(always)]
    pub(super) fn next<const N: usize, const E: usize>(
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

/// Marks the targets whose rows are shifted copies of the previous target's (`Workspace::shift`),
/// keeping the material indices there; a target of another material than the previous one of its
/// set is not marked, so that a lane group is of one material.
#[inline]
pub(crate) fn mark_shifted<T: Real, const D: usize, const N: usize, const E: usize, const L: usize>(
    ws: &mut Workspace<T, D, N, E, L>,
    n_real: usize,
    n_virt: usize,
) {
    let mut prev = 0u8;
    for (t, m) in ws.shift.iter_mut().take(n_real.max(n_virt)).enumerate() {
        let mats = *m & !SHIFT_BITS;
        let same = |bit: u32| t == 0 || (mats >> bit) & 7 == (prev >> bit) & 7;
        let step1 = t < n_virt && ws.r2v.shifted(t) && ws.r2v_grad.shifted(t) && same(VIRT_MATERIAL_BIT);
        let step2 = t < n_real && ws.v2r.shifted(t) && ws.v2r_grad.shifted(t) && same(REAL_MATERIAL_BIT);
        *m = mats | step1 as u8 | (step2 as u8) << 1;
        prev = mats;
    }
}

/// True when targets `t + 1 .. t + LANES` all have `bit` in `shift`: rows `t .. t + LANES` are
/// then shifted copies of row `t`.
#[inline(always)]
fn group(shift: &[u8], t: usize, bit: u8) -> bool {
    shift.get(t + 1..t + LANES).is_some_and(|s| s.iter().all(|&m| m & bit != 0))
}

/// One pass of the step over a range of targets, as [`walk`] drives it: what it computes for a
/// lane group and for one target alone. Each pass is a type (its inputs and the range's output
/// slices), its methods `#[inline(always)]`, so the walk compiles into one loop per pass.
pub(super) trait Pass<'a, T: Real, const D: usize> {
    /// Whether a lane group may start at target `t` (beyond its rows being shifted copies).
    fn eligible(&self, t: usize) -> bool;
    /// Computes the lane group at `k` of the range, whose first target's rows are `rows`.
    fn lanes(&mut self, k: usize, rows: &LaneRows<'a, T, D>) -> Result<()>;
    /// Computes target `t` (at `k` of the range) alone; `false` ends the walk.
    fn one(&mut self, k: usize, t: usize) -> Result<bool>;
}

/// Walks the targets `off .. off + n` of one range (`k` counts from 0 at `off`): where targets
/// `k .. k + LANES` lie in the range, the pass allows a group at the first one
/// ([`Pass::eligible`]) and their rows are shifted copies of its rows (`bit` of `shift`,
/// [`mark_shifted`]), [`Pass::lanes`] computes them as one group; else [`Pass::one`] computes
/// target `k` alone.
#[inline(always)]
pub(super) fn walk<'a, P: Pass<'a, T, D>, T: Real, const D: usize, const N: usize, const E: usize>(
    pass: &mut P,
    off: usize,
    n: usize,
    (shift, bit): (&[u8], u8),
    (interp, grad): (&'a InterpRows<T, N, E>, &'a GradRows<T, D, N, E>),
) -> Result<()> {
    let mut k = 0;
    let mut last = None;
    while k < n {
        let t = off + k;
        if k + LANES <= n && pass.eligible(t) && group(shift, t, bit) {
            let rows = LaneRows::next(&mut last, t, shift, bit, interp, grad);
            pass.lanes(k, &rows)?;
            k += LANES;
            continue;
        }
        if !pass.one(k, t)? {
            break;
        }
        k += 1;
    }
    Ok(())
}
