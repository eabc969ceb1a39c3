//! Eq. 28-30 applied: the corrected interpolation of values and sources and the corrected
//! gradient (difference form) of velocity and in-plane stress, for one target and for a lane
//! group of targets, each lane with the scalar path's sums in its order.

use crate::error::{Error, Result};
use crate::num::lanes::{Lane, LANES};
use crate::num::Real;
use crate::operator::rows::{GradRows, InterpRows, Row};
use crate::state::{self, stress_count, Fields, Sources, Unknowns};
use crate::material::Source;

/// Stress components whose gradient enters `div sigma` (both indices in-plane).
pub(super) fn in_plane(d: usize) -> &'static [usize] {
    match d {
        1 => &[0],
        2 => &[0, 1, 3],
        _ => &[0, 1, 2, 3, 4, 5],
    }
}

/// A lane group reached past its source set: impossible for rows built by the operators (the
/// last lane's indices are entries of its own row), reported rather than computed wrong.
pub(super) fn lane_error() -> Error {
    Error::Invalid {
        what: "operator rows marked as shifted reach past the source set",
    }
}

/// The particles `j .. j + LANES` of `data`, if there.
#[inline(always)]
pub(super) fn window<X>(data: &[X], j: usize) -> Result<&[X; LANES]> {
    data.get(j..j + LANES)
        .and_then(|w| <&[X; LANES]>::try_from(w).ok())
        .ok_or_else(lane_error)
}

/// True when the sources of the particles `j .. j + LANES` for every `j` of `js` are all zero
/// (their `quiet` flags, `Workspace::real_quiet`): an interpolation of them is `+0` in every
/// lane, which is what the sum from `+0` of finite weights times `+0` or `-0` gives.
#[inline(always)]
pub(super) fn sources_silent(quiet: &[u8], js: impl Iterator<Item = usize>) -> Result<bool> {
    let mut all = true;
    for j in js {
        all &= window(quiet, j)?.iter().all(|&q| q != 0);
    }
    Ok(all)
}

/// Interpolation of `data` and of `srcs` (the components dimension `D` uses) by row `i` of `op`.
#[inline(always)]
pub(super) fn interp_one<T: Real, F: Unknowns<T>, S: Sources<T>, const D: usize, const N: usize, const E: usize>(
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
            state::add_scaled_from::<T, F, D>(&mut u, wj, f);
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
pub(super) fn interp_lanes<T: Real, F: Unknowns<T>, S: Sources<T>, const D: usize>(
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
pub(super) fn interp_lanes_loop<T: Real, F: Unknowns<T>, S: Sources<T>, const D: usize>(
    row: &Row<'_, T, ()>,
    data: &[F],
    srcs: &[S],
    quiet: &[u8],
) -> Result<(Fields<Lane<T>>, [Lane<T>; 6], Lane<T>)> {
    let ns = stress_count(D);
    let mut u = state::zero::<T, Lane<T>>();
    let z = Lane::splat(T::ZERO);
    let (mut ss, mut se) = ([z; 6], z);
    // Every source read is zero: the source sums stay +0 (see `Workspace::real_quiet`).
    let silent = sources_silent(quiet, row.pairs().map(|(j, _)| j))?;
    for (j, wj) in row.pairs() {
        let f = state::load::<T, F, D>(window(data, j)?);
        let wl = Lane::splat(wj);
        state::add_scaled::<T, Lane<T>, D>(&mut u, wl, &f);
        if !silent {
            let (sl, el) = state::load_sources::<T, S, D>(window(srcs, j)?);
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
pub(super) const FIXED: usize = 4;

/// One component of the windows `w` (lane `l` from particle `l` of each window).
#[inline(always)]
pub(super) fn gather<T: Real, X>(w: &[X; LANES], c: impl Fn(&X) -> T) -> Lane<T> {
    Lane(core::array::from_fn(|l| c(&w[l % LANES])))
}

/// [`interp_lanes`] for a row of exactly `K` neighbours (`base + off[p]`, weights `w`), one
/// component at a time: each component's sum is the general path's, term by term in its order
/// (from zero, then neighbour 0, 1, ...), so the bits are the same; what changes is that the
/// neighbour loop is unrolled and one sum is live at a time instead of all of them.
#[inline(always)]
#[allow(clippy::type_complexity)]
pub(super) fn interp_lanes_fixed<T: Real, F: Unknowns<T>, S: Sources<T>, const D: usize, const K: usize>(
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
    let mut u = state::zero::<T, Lane<T>>();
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
pub(super) fn gradients_lanes<T: Real, F: Unknowns<T>, const D: usize>(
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
        let f = state::load::<T, F, D>(window(data, j)?);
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

/// The velocity gradient `gv[a][k] = d v_a / d x_k` and the gradients of the in-plane stress
/// components `gs[c][k]` at target `i`, in one pass over its neighbours. Each component is summed
/// in the order of [`crate::operator::GradientOp::apply`]: the own term, then the neighbours in stencil order.
#[inline(always)]
pub(super) fn gradients<T: Real, F: Unknowns<T>, const D: usize, const N: usize, const E: usize>(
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
