//! Bar-specific outputs: analytical references of the probes, their error figures, their plots.

use crate::outputs::analytic::{ElasticBar, PerzynaN0Wall};
use crate::outputs::metrics::{compare, Metrics};
use crate::case::setup::{Geometry, ProbeSpec, Setup};
use crate::outputs::svg::{Plot, Series};
use serde::Serialize;
use std::collections::BTreeMap;
use tsph::{Field, Model};

/// Most image evaluations of the exact elastic solution for one probe (rows times images), about
/// a second of work.
pub const REFERENCE_WORK_MAX: f64 = 1e9;

/// A reference solution as a function of time.
pub type RefFn = Box<dyn Fn(f64) -> f64>;

/// Error figures with the name of the reference.
#[derive(Debug, Clone, Serialize)]
pub struct ProbeMetrics {
    /// The analytical reference.
    pub reference: &'static str,
    /// Figures.
    #[serde(flatten)]
    pub metrics: Metrics,
}

/// The analytical reference of probe `p`, the end of the window where it holds, and its name.
pub fn reference(s: &Setup, p: &ProbeSpec) -> Option<(RefFn, f64, &'static str)> {
    if let Some(r) = p.reference {
        return Some((Box::new(move |t| r.at(t)), r.end, "the probe's reference in the case file"));
    }
    let Geometry::Bar { length, .. } = s.geometry else {
        return None;
    };
    // The references below are those of the paper's bar ([loading], at rest).
    if s.boundary.is_some() || s.initial.is_some() {
        return None;
    }
    let bar = ElasticBar {
        length,
        density: s.material.density,
        young: s.material.young,
        v0: s.v0,
        duration: s.duration,
    };
    let x = p.x[0];
    // The exact solution sums one image per reflection: with `c t / (2 L)` images at each of
    // the history's rows and the plot's 4000 points, skip the reference when that work is
    // beyond `REFERENCE_WORK_MAX` (a very stiff or very long run would hang its analysis).
    let rows = s.steps as f64 + 4001.0;
    let images = bar.c() * s.steps as f64 * s.dt / (2.0 * length) + 1.0;
    let feasible = rows * images <= REFERENCE_WORK_MAX;
    match (&s.material.model, p.field) {
        (Model::Elastic, _) if !feasible => None,
        (Model::Elastic, Field::Velocity(0)) => Some((
            Box::new(move |t| bar.velocity(x, t)),
            f64::INFINITY,
            "elastic bar, exact (d'Alembert with reflections)",
        )),
        (Model::Elastic, Field::Stress(0)) => Some((
            Box::new(move |t| bar.stress(x, t)),
            f64::INFINITY,
            "elastic bar, exact (d'Alembert with reflections)",
        )),
        (Model::Perzyna(pz), Field::Stress(0))
            if pz.exponent == 0.0 && (x - length).abs() <= 1e-9 * length =>
        {
            let (w, end) = PerzynaN0Wall::new(bar, pz.yield_stress, pz.hardening, pz.fluidity)?;
            Some((
                Box::new(move |t| w.stress(t)),
                end,
                "eq. 38 (Perzyna N = 0, stress at the fixed end)",
            ))
        }
        _ => None,
    }
}

/// Error figures of every probe that has a reference, and one plot per probe.
pub fn analyse(
    s: &Setup,
    history: &[(f64, Vec<f64>)],
) -> (BTreeMap<String, ProbeMetrics>, Vec<(String, Plot)>) {
    let mut metrics = BTreeMap::new();
    let mut plots = Vec::new();
    for (k, p) in s.probes.iter().enumerate() {
        let samples: Vec<(f64, f64)> = history.iter().map(|(t, row)| (*t, row[k])).collect();
        let r = reference(s, p);
        if let Some((f, end, describe)) = &r {
            if let Some(m) = compare(&samples, *end, f) {
                metrics.insert(
                    p.name.clone(),
                    ProbeMetrics {
                        reference: describe,
                        metrics: m,
                    },
                );
            }
        }
        plots.push((
            format!("{}.svg", p.name),
            probe_plot(s, p, &samples, r.as_ref().map(|r| r.0.as_ref())),
        ));
    }
    (metrics, plots)
}

/// The analytical reference on `[0, end]` as a dashed red series, on a fine grid (4000 points, so
/// that its jumps are drawn sharp), time in ms, values times `scale`.
pub fn reference_series(f: &dyn Fn(f64) -> f64, end: f64, scale: f64) -> Series {
    let n = 4000;
    Series {
        label: "analytical".into(),
        color: "#d62728",
        dashed: true,
        points: (0..=n)
            .map(|k| {
                let t = end * k as f64 / n as f64;
                (t * 1e3, f(t) * scale)
            })
            .collect(),
    }
}

/// A probe against time, with its reference drawn on a fine grid so jumps are sharp.
pub fn probe_plot(
    s: &Setup,
    p: &ProbeSpec,
    samples: &[(f64, f64)],
    reference: Option<&dyn Fn(f64) -> f64>,
) -> Plot {
    let (scale, unit, what) = match (p.reaction, p.field) {
        (Some((_, false)), _) if s.geometry.dim() == 2 => (1e-3, "kN/m", "normal force on the face (tension positive)"),
        (Some(_), _) => (1e-3, "kPa", "normal traction on the face (tension positive)"),
        (None, f) => match f {
        Field::Stress(_) => (1e-3, "kPa", "stress σ (tension positive)"),
        Field::Velocity(_) => (1.0, "m/s", "velocity v (along the axis)"),
        Field::Evp => (1.0, "-", "equivalent viscoplastic strain"),
        },
    };
    let mut series = Vec::new();
    if let Some(f) = reference {
        series.push(reference_series(f, samples.last().map_or(0.0, |x| x.0), scale));
    }
    let (nr, _) = s.geometry.counts();
    let method = match s.method {
        crate::case::setup::Method::Tsph => "TSPH",
        crate::case::setup::Method::Tg { .. } => "Taylor-Galerkin",
        crate::case::setup::Method::Newmark => "Newmark",
    };
    series.push(Series {
        label: format!("{method}, {nr} particles, dt = {:e} s", s.dt),
        color: "#1f77b4",
        dashed: false,
        points: samples.iter().map(|&(t, y)| (t * 1e3, y * scale)).collect(),
    });
    let at = match s.geometry {
        _ if p.reaction.is_some() => format!("face {:?}", p.reaction.map(|r| r.0)),
        Geometry::Bar { .. } => format!("x = {} m", p.x[0]),
        Geometry::Specimen { .. } => format!("(x, y) = ({}, {}) m", p.x[0], p.x[1]),
        Geometry::Block { .. } => format!("(x, y, z) = ({}, {}, {}) m", p.x[0], p.x[1], p.x[2]),
    };
    Plot {
        title: format!("{}: {} at {at}", s.name, p.name),
        xlabel: "time t [ms]".into(),
        ylabel: format!("{what} [{unit}]"),
        series,
        ..Default::default()
    }
}
