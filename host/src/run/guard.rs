//! Blow-up guard: a run whose largest speed grows beyond what its loads can deliver is a failure,
//! stopped before its values overflow, and a summary with a non-finite figure is not complete.
//!
//! **The bound.** The host's loads are prescribed velocities (the bar pushed at `x = 0` with
//! `loading.velocity`, the specimen's top face pressed down with it) on a body initially at rest
//! and unstressed; no stress is prescribed except zero on free faces. A wave started by a boundary
//! moving at `v0` carries the particle speed `|v0|` (1D: `v = v0`, stress `rho c v0`); reflection at
//! a free face doubles it, and the plane-strain specimen's corners and the scheme's overshoot
//! (a few per cent to tens of per cent at a jump) add to that, so no stable run comes near `4 |v0|`
//! (the shipped cases stay below `1.5 |v0|`). A prescribed stress `sigma` would add `|sigma| / (rho c)`
//! (the speed a stress jump creates in a wave of speed `c`); the host prescribes none beyond zero.
//! The guard allows [`SPEED_FACTOR`] = 10 times that: `max |v| <= 10 |v0|`. Exceeding it is a blow-up
//! (an unstable time step, say): the run stops with exit code 1 and `complete: false`. An unstable
//! mode grows by a bounded factor per step, so the stop comes long before any value overflows;
//! a non-finite speed (the square of a huge but finite velocity that overflowed) stops it too.
//!
//! [`crate::case::setup::prepare`] refuses loads whose bounded speed `10 |v0|` or the stress it can make,
//! `rho c 10 |v0|`, would have a square outside the scalar type's range, so that the bound is
//! reached before the arithmetic of the step (which squares speeds and stresses) overflows.

use crate::case::limits::SPEED_FACTOR;
use crate::outputs::summary::Summary;
use crate::case::setup::Setup;

/// The largest speed `[m/s]` a run of `s` may reach: `SPEED_FACTOR |v0|` for the paper's loading.
///
/// For a user-defined problem (`[[boundary]]` entries, an `[initial]` state) `v0` is the sum of
/// what every load can deliver: each prescribed velocity's peak, each prescribed traction's peak
/// over `rho c_s` (the slower wave makes the larger speed of the two), the initial speed, and the
/// initial stress's largest component over `rho c_s`. A sum, so that loads that add up (two faces
/// pushed towards each other, a moving body hitting a pushed face) stay inside the bound.
pub fn speed_bound(s: &Setup) -> f64 {
    if s.boundary.is_none() && s.initial.is_none() {
        return SPEED_FACTOR * s.v0.abs();
    }
    SPEED_FACTOR * deliverable_speed(s)
}

/// The speed the loads of a user-defined problem can deliver [m/s] (see [`speed_bound`]).
fn deliverable_speed(s: &Setup) -> f64 {
    // The slower wave speed of the dimension: c_s in 2D and 3D, the bar's c in 1D; of several
    // materials the smallest impedance (a load delivers the largest speed there).
    let z_of = |m: &tsph::Material<f64>| m.density * if s.geometry.dim() == 1 { m.wave_speed(1) } else { (m.shear_modulus() / m.density).sqrt() };
    let z = s.materials.iter().map(|e| z_of(&e.material)).fold(z_of(&s.material), f64::min);
    let mut v = 0.0;
    if let Some(faces) = &s.boundary {
        for f in faces {
            for tf in std::iter::once(&f.normal).chain(f.shear.iter()) {
                v += match f.kind {
                    crate::case::faces::Kind::Velocity => crate::case::faces::peak(tf),
                    crate::case::faces::Kind::Traction => crate::case::faces::peak(tf) / z,
                    _ => 0.0,
                };
            }
        }
    } else {
        v += s.v0.abs();
    }
    if let Some(i) = &s.initial {
        v += i.peak_speed();
        v += i.peak_stress() / z;
    }
    v
}

/// `Err(why)` if the largest speed after step `step` shows a blow-up.
pub fn check_speed(s: &Setup, speed: f64, step: u64) -> Result<(), String> {
    let bound = speed_bound(s);
    if speed <= bound {
        return Ok(());
    }
    let what = if speed.is_finite() {
        format!("the largest speed {speed:.3e} m/s exceeds")
    } else {
        "the largest speed is not finite (its square overflowed), beyond".to_string()
    };
    Err(format!(
        "blow-up at step {step} (t = {:.6e} s): {what} the bound {bound:.3e} m/s, {SPEED_FACTOR} times the \
         speed the loads can deliver, {} m/s (see docs/robustness.md); the time step may be \
         above the stability limit (time.allow_unstable)",
        step as f64 * s.dt,
        crate::case::file::short(bound / SPEED_FACTOR)
    ))
}

/// Every number of a summary that must be finite, with its name.
fn numbers(s: &Summary) -> Vec<(String, f64)> {
    let mut v = vec![
        ("dt".to_string(), s.dt),
        ("end_time".to_string(), s.end_time),
        ("h_over_dx".to_string(), s.h_over_dx),
        ("courant".to_string(), s.courant),
        ("wall_seconds".to_string(), s.wall_seconds),
        ("max_speed".to_string(), s.max_speed),
    ];
    for (k, e) in &s.errors {
        v.push((format!("errors.{k}"), *e));
    }
    for (k, m) in &s.metrics {
        let m = m.metrics;
        for (f, x) in [("l1", m.l1), ("plateau", m.plateau), ("overshoot", m.overshoot), ("undershoot", m.undershoot)] {
            v.push((format!("metrics.{k}.{f}"), x));
        }
    }
    if let Some(t) = s.first_yield_time {
        v.push(("first_yield_time".into(), t));
    }
    if let Some(b) = &s.band {
        for (f, x) in [
            ("evp_max", b.evp_max),
            ("angle_deg", b.angle_deg),
            ("angle_mean_evp", b.angle_mean_evp),
            ("width_at_quarter_height", b.width_at_quarter_height),
            ("yielded_fraction", b.yielded_fraction),
            ("free_side_upper_evp_max", b.free_side_upper_evp_max),
            ("checkerboard", b.checkerboard),
        ] {
            v.push((format!("band.{f}"), x));
        }
    }
    v
}

/// Marks a summary with a non-finite figure as not complete (JSON has no `inf` or `NaN`; they
/// would be written as `null`): every value in a complete summary is finite. Returns the
/// failure it recorded, if any.
pub fn seal(s: &mut Summary) -> Option<String> {
    if !s.complete {
        return None;
    }
    let bad: Vec<String> = numbers(s).into_iter().filter(|(_, x)| !x.is_finite()).map(|(k, _)| k).collect();
    if bad.is_empty() {
        return None;
    }
    let f = format!("non-finite figures in the summary: {}", bad.join(", "));
    s.complete = false;
    s.failure = Some(f.clone());
    Some(f)
}
