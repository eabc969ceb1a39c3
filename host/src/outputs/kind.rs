//! [`OutputSet`]: which outputs each geometry kind writes, decided here once (an exhaustive match,
//! so a new kind cannot compile into a silent default). The probe plots and `history.csv` are
//! every kind's ([`crate::outputs::bar`] draws the plots); the field outputs are the kind's own.

use crate::case::setup::{Geometry, Setup};
use crate::error::RunError;
use crate::outputs::snapshot::Snapshot;
use crate::outputs::specimen::BandReport;
use std::path::Path;

/// The outputs of one geometry kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputSet {
    /// A 1D bar: `fields.csv` along the bar and the VTU series (TSPH, Taylor-Galerkin).
    Bar,
    /// A 2D specimen: `body.svg` (before the run), `fields.csv`, `deformed.svg`, the VTU series;
    /// with a plastic material (`plastic`) also `evp.svg` and, under the paper's loading, the
    /// band report (see [`crate::outputs::specimen::finish`]).
    Specimen {
        /// Some material of the case is viscoplastic (Perzyna): the evp field can be non-zero.
        plastic: bool,
    },
    /// A 3D block: `body.svg` (a section, before the run), `fields.csv`, `plane.svg`, the VTU
    /// series.
    Block,
}

impl OutputSet {
    /// The output set of the case's geometry.
    pub fn of(s: &Setup) -> OutputSet {
        match s.geometry {
            Geometry::Bar { .. } => OutputSet::Bar,
            Geometry::Specimen { .. } => OutputSet::Specimen { plastic: s.plastic() },
            Geometry::Block { .. } => OutputSet::Block,
        }
    }

    /// The field outputs written from the last state that a failed run lists as missing.
    pub fn field_files(self) -> &'static [&'static str] {
        match self {
            OutputSet::Bar => &[],
            OutputSet::Specimen { plastic: true } => &["fields.csv", "evp.svg", "deformed.svg"],
            // An elastic body has no viscoplastic strain: no map of it.
            OutputSet::Specimen { plastic: false } => &["fields.csv", "deformed.svg"],
            OutputSet::Block => &["fields.csv", "plane.svg"],
        }
    }

    /// The outputs of the kind a complete run leaves besides `history.csv` and the probe plots
    /// (the list a summary's `missing` is drawn from).
    pub fn expected(self, s: &Setup) -> Vec<String> {
        let mut v: Vec<String> = self.field_files().iter().map(|f| f.to_string()).collect();
        if self.keeps_last_good() {
            v.push(format!("{}.pvd", s.name));
        }
        if self != OutputSet::Bar {
            // Written before the first step (crate::outputs::picture).
            v.push(crate::outputs::picture::FILE.into());
        }
        v
    }

    /// `true` if a failed run writes its last good state as a VTU snapshot (computed again).
    pub fn keeps_last_good(self) -> bool {
        match self {
            OutputSet::Bar => false,
            OutputSet::Specimen { .. } | OutputSet::Block => true,
        }
    }

    /// Writes the field outputs from the last state `last` and the VTU series `vtu`; the
    /// specimen's band report (from the first yield time), when it means something.
    pub fn finish(self, s: &Setup, out: &Path, last: &Snapshot, vtu: &[(f64, String)], first_yield: Option<f64>) -> Result<Option<BandReport>, RunError> {
        match self {
            OutputSet::Bar => crate::outputs::specimen::finish_bar(s, out, last, vtu).map(|()| None),
            OutputSet::Specimen { plastic } => crate::outputs::specimen::finish(s, out, last, vtu, first_yield, plastic),
            OutputSet::Block => crate::outputs::block::finish(s, out, last, vtu).map(|()| None),
        }
    }
}
