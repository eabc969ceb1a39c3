//! The paper's problems as [`Problem`] constructors: the boundary conditions of section 4 in one
//! place, shared by the host, the firmware and the WASM module.

use crate::boundary::{Boundary, TimeFunction};
use crate::error::{Error, Result};
use crate::domain::lattice::{Face, Lattice};
use crate::limiter::Limiter;
use crate::material::Material;
use crate::problem::{Kernel, Method, Problem};
use crate::Real;

/// The 1D bar of section 4.1: `particles` real particles on `[0, length]`, pushed at `x = 0`
/// with velocity `v0` for `0 <= t < duration`, fixed at `x = length`.
///
/// # Errors
///
/// [`Error::NonFinite`], [`Error::OutOfRange`] or [`Error::Capacity`] from the boundary
/// conditions ([`Boundary::push`]) and the lattice ([`Lattice::new`]: fewer than 2 particles, a
/// length that is not positive). The problem itself is validated later, by
/// [`Solver::new`](crate::Solver::new).
pub fn bar<T: Real>(
    length: T,
    particles: usize,
    material: Material<T>,
    v0: T,
    duration: T,
    dt: T,
    kernel: Kernel<T>,
) -> Result<Problem<T, 1>> {
    let mut boundary = Boundary::new();
    boundary.velocity(Face::low(0), 0, TimeFunction::Pulse { value: v0, duration })?;
    boundary.fixed(Face::high(0), 1)?;
    Ok(paper(Lattice::new([particles], [length])?, material, boundary, dt, kernel))
}

/// The half specimen of section 4.2 (as read in docs/method.md): `[0, width] x [0, height]`, `x = 0`
/// symmetry axis (`vx = 0`, `sxy = 0`), `x = width` free (`sxx = sxy = 0`), `y = 0` fixed, `y =
/// height` pressed down (`vy = -v0` for `0 <= t < duration`, `sxy = 0`). The fixed bottom is
/// applied last, so it holds at the bottom corners.
///
/// # Errors
///
/// As [`bar`] (at least 2 particles along each axis).
#[allow(clippy::too_many_arguments)]
pub fn specimen<T: Real>(
    width: T,
    height: T,
    nx: usize,
    ny: usize,
    material: Material<T>,
    v0: T,
    duration: T,
    dt: T,
    kernel: Kernel<T>,
) -> Result<Problem<T, 2>> {
    let mut boundary = Boundary::new();
    boundary.symmetry(Face::low(0), 2)?;
    boundary.traction_free(Face::high(0), 2)?;
    boundary.velocity(Face::high(1), 1, TimeFunction::Pulse { value: -v0, duration })?;
    boundary.stress(Face::high(1), 3, TimeFunction::Constant(T::ZERO))?;
    boundary.fixed(Face::low(1), 2)?;
    Ok(paper(Lattice::new([nx, ny], [width, height])?, material, boundary, dt, kernel))
}

/// The paper's scheme on `lattice`: TSPH as printed (no limiter), with a `dt` that must be within
/// the stability limit.
fn paper<T: Real, const D: usize>(lattice: Lattice<T, D>, material: Material<T>, boundary: Boundary<T>, dt: T, kernel: Kernel<T>) -> Problem<T, D> {
    Problem { lattice, material, materials: crate::Materials::new(), boundary, dt, kernel, method: Method::Tsph, allow_unstable: false, limiter: Limiter::None }
}

/// Steps that reach `end` with step `dt`: `end / dt` when it is within 1e-6 of a whole number
/// (so that 12e-3 / 5e-5 is 240 steps, not 241), else rounded up.
///
/// # Errors
///
/// [`Error::OutOfRange`] (`end`) if `end / dt` is not a positive finite number or exceeds
/// 1e15 steps.
pub fn steps_for(end: f64, dt: f64) -> Result<u64> {
    let r = end / dt;
    if !(r.is_finite() && r > 0.0 && dt > 0.0) {
        return Err(Error::OutOfRange {
            name: "end",
            requirement: "positive, with a positive dt",
        });
    }
    let n = if libm::fabs(r - libm::round(r)) < 1e-6 {
        libm::round(r)
    } else {
        libm::ceil(r)
    };
    if n > 1e15 {
        return Err(Error::OutOfRange {
            name: "end",
            requirement: "at most 1e15 steps of dt",
        });
    }
    Ok(n as u64)
}
