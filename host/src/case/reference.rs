//! A probe's expected curve from the case file: `reference = { value, shift, end, time }`, the
//! curve `value f(t - shift)` (zero before `shift`) with `f` a time function of the same
//! vocabulary as the boundary conditions' (docs/case-files.md, "Probe references"). The run
//! compares the probe with it like with a built-in analytical solution: the error figures go to
//! `summary.json` (`errors`, `metrics`), the curve to the probe's SVG.

use crate::case::file::{InputError, Loaded, ReferenceSection};
use tsph::TimeFunction;

/// A validated probe reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeReference {
    /// The curve's value, in the probe's unit.
    pub value: f64,
    /// Shift of the time function [s], zero or positive.
    pub shift: f64,
    /// End of the comparison window [s] (infinite: the whole run).
    pub end: f64,
    /// The unit time function.
    pub time: TimeFunction<f64>,
}

impl ProbeReference {
    /// The curve at time `t` [s].
    pub fn at(&self, t: f64) -> f64 {
        if t < self.shift {
            0.0
        } else {
            self.value * self.time.at(t - self.shift)
        }
    }
}

/// Validates the `reference` of probe entry `k` (0-based), if it has one.
pub fn parse(l: &Loaded, k: usize, r: Option<&ReferenceSection>) -> Result<Option<ProbeReference>, InputError> {
    let Some(r) = r else {
        return Ok(None);
    };
    let err = |m: String| l.error_in("probe", k, "reference", m);
    if !r.value.is_finite() {
        return Err(err(format!("`value` must be a finite number, in the probe's unit (got {})", r.value)));
    }
    let shift = r.shift.unwrap_or(0.0);
    if !(shift.is_finite() && shift >= 0.0) {
        return Err(err(format!("`shift` must be zero or positive [s] (got {shift})")));
    }
    let end = match r.end {
        None => f64::INFINITY,
        Some(e) if e.is_finite() && e > shift => e,
        Some(e) => return Err(err(format!("`end` must be a time after `shift` = {shift} s [s] (got {e})"))),
    };
    let time = crate::case::faces::time_function_in(l, ("probe", k, "reference"), r.time.as_ref())?;
    Ok(Some(ProbeReference { value: r.value, shift, end, time }))
}
