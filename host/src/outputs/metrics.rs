//! Error figures of a sampled history against an analytical reference.

use serde::Serialize;

/// Errors of one probe against its reference over a time window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// Relative L1 error `sum |num - ref| / sum |ref|` over the window (uniform samples).
    pub l1: f64,
    /// Largest `|num - ref|` on the plateaus (samples whose reference has the same sign, not zero,
    /// 0.25 ms before and after: at least 0.25 ms from a jump), relative to the peak `max |ref|`.
    pub plateau: f64,
    /// `max(0, max |num| - peak) / peak`.
    pub overshoot: f64,
    /// Largest excursion to the other side of zero where the reference is zero after a pulse (and
    /// still zero 0.25 ms later, so the early foot of the next pulse does not count), relative to
    /// the peak: `max(0, -s num) / peak`, `s` the sign of the last pulse.
    pub undershoot: f64,
    /// Peak of the reference `max |ref|`.
    pub peak: f64,
    /// Window `[start, end]` [s].
    pub window: [f64; 2],
}

/// Computes [`Metrics`] for samples `(t, num)` against `reference(t)`, over `t <= end`.
///
/// At a jump of the reference the sample is compared with the mean of its two one-sided values
/// (taken 1e-9 of the window away), so that a sample that falls on the jump time does not count
/// as a full jump error on whichever side round-off puts it.
pub fn compare(samples: &[(f64, f64)], end: f64, reference: impl Fn(f64) -> f64) -> Option<Metrics> {
    let last = samples
        .iter()
        .map(|s| s.0)
        .filter(|t| *t <= end * (1.0 + 1e-12))
        .fold(0.0, f64::max);
    let eps = 1e-9 * last.max(f64::MIN_POSITIVE);
    let at = |t: f64| {
        let (a, b) = (reference(t - eps), reference(t + eps));
        if a == b {
            a
        } else {
            0.5 * (a + b)
        }
    };
    let pts: Vec<(f64, f64, f64)> = samples
        .iter()
        .filter(|(t, _)| *t <= end * (1.0 + 1e-12))
        .map(|&(t, y)| (t, y, at(t)))
        .collect();
    let peak = pts.iter().map(|p| p.2.abs()).fold(0.0, f64::max);
    if pts.is_empty() || peak <= 0.0 {
        return None;
    }
    let num: f64 = pts.iter().map(|p| (p.1 - p.2).abs()).sum();
    let den: f64 = pts.iter().map(|p| p.2.abs()).sum();
    let margin = 0.25e-3;
    let mut plateau = 0.0_f64;
    let mut overshoot = 0.0_f64;
    let mut undershoot = 0.0_f64;
    let mut last_sign = 0.0;
    for &(t, y, r) in &pts {
        let (a, b) = (reference(t - margin), reference(t + margin));
        let same = |q: f64| q != 0.0 && q.signum() == r.signum();
        if r != 0.0 && same(a) && same(b) {
            plateau = plateau.max((y - r).abs());
        }
        overshoot = overshoot.max(y.abs() - peak);
        if r != 0.0 {
            last_sign = r.signum();
        } else if last_sign != 0.0 && b == 0.0 {
            undershoot = undershoot.max(-last_sign * y);
        }
    }
    Some(Metrics {
        l1: num / den,
        plateau: plateau / peak,
        overshoot: overshoot.max(0.0) / peak,
        undershoot: undershoot.max(0.0) / peak,
        peak,
        window: [pts[0].0, pts[pts.len() - 1].0],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-built history: a unit pulse on [1, 3) sampled between the jumps, numerically 1.1 on
    /// the first pulse sample, 0.95 mid-pulse, then -0.2 after the pulse.
    /// L1 = (0.1 + 0.05 + 0.2) / (4 samples of 1).
    #[test]
    fn figures_by_hand() {
        let r = |t: f64| if (1.0..3.0).contains(&t) { 1.0 } else { 0.0 };
        let s = [(0.25, 0.0), (0.75, 0.0), (1.25, 1.1), (1.75, 1.0), (2.25, 0.95), (2.75, 1.0), (3.25, -0.2), (3.75, 0.0)];
        let m = compare(&s, 10.0, r).unwrap();
        assert!((m.l1 - 0.35 / 4.0).abs() < 1e-12, "{m:?}");
        assert!((m.overshoot - 0.1).abs() < 1e-12);
        assert!((m.undershoot - 0.2).abs() < 1e-12);
        assert!((m.plateau - 0.1).abs() < 1e-12);
        assert_eq!(m.peak, 1.0);
        // A sample on a jump is compared with the mean of the two sides: 0.5 there is no error.
        let s = [(0.5, 0.0), (1.0, 0.5), (2.0, 1.0), (3.0, 0.5), (3.5, 0.0)];
        let m = compare(&s, 10.0, r).unwrap();
        assert!(m.l1.abs() < 1e-12, "{m:?}");
    }
}
