//! [`Summary`]: a run's figures as written to `summary.json`, shared by the driver
//! ([`crate::run`]) and [`crate::run::guard`], which seals it.

use crate::outputs::bar::ProbeMetrics;
use crate::outputs::specimen::BandReport;
use serde::Serialize;
use std::collections::BTreeMap;

/// A finished (or failed) run's figures, as written to `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Case name.
    pub case: String,
    /// Case hash (of the case text and the `--set` overrides, 16 hex digits): a checkpoint in
    /// this folder must carry the same.
    pub case_hash: String,
    /// Case kind.
    pub kind: String,
    /// Method.
    pub method: String,
    /// Largest number of Jacobi iterations in one step (Taylor-Galerkin, consistent mass).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jacobi_iterations_max: Option<u32>,
    /// Scalar type.
    pub precision: String,
    /// Steps taken.
    pub steps: u64,
    /// Time step [s].
    pub dt: f64,
    /// Time reached [s].
    pub end_time: f64,
    /// Real particles.
    pub n_real: usize,
    /// Virtual particles.
    pub n_virtual: usize,
    /// Smoothing length over spacing.
    pub h_over_dx: f64,
    /// Courant number `c dt / dx` of the fastest wave.
    pub courant: f64,
    /// Wall-clock seconds of the time loop (all pieces of a resumed run).
    pub wall_seconds: f64,
    /// Largest `|v|` over all particles and steps [m/s].
    pub max_speed: f64,
    /// History checksum (FNV-1a 64, 16 hex digits).
    pub checksum: String,
    /// L1 error of each probe that has an analytical solution.
    pub errors: BTreeMap<String, f64>,
    /// All error figures of those probes.
    pub metrics: BTreeMap<String, ProbeMetrics>,
    /// Time of the first viscoplastic flow at a real particle [s], if any.
    pub first_yield_time: Option<f64>,
    /// Largest `|balance|` of `energy.csv` relative to the largest energy in play (TSPH and
    /// Taylor-Galerkin runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy_balance_error: Option<f64>,
    /// `true` when `energy_balance_error` exceeds [`crate::run::energy::BALANCE_LIMIT`] (5 %): the
    /// ledger does not close and the energy figures of the run are not to be trusted (the run
    /// also says so on stderr).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub energy_balance_exceeded: bool,
    /// The largest absolute principal total strain of the run, over every particle, looked at
    /// every `max(1, steps / 100)` steps and at the last step; TSPH and Taylor-Galerkin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_strain: Option<f64>,
    /// `true` when `max_strain` exceeds [`crate::outputs::strain::SMALL_STRAIN_LIMIT`] (5 %): the
    /// run left the small-strain model (also said on stderr).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub small_strain_exceeded: bool,
    /// Shear band figures (specimen).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub band: Option<BandReport>,
    /// `true` if the run reached its end time.
    pub complete: bool,
    /// Why it stopped early.
    pub failure: Option<String>,
    /// The outputs of a complete run that this folder lacks (empty if complete).
    pub missing: Vec<String>,
    /// Every file the run may write at the folder's top level (its VTU snapshots aside, which
    /// are `vtu/<case>_NNNNNN.vtu`): the files `--force` may remove, no others.
    pub files: Vec<String>,
}
