//! All integration tests of this crate in one binary (one link, one instantiation of the
//! generic solver): each file below is a module; `cargo test --test suite NAME` filters.

mod common;

#[path = "bar.rs"]
mod bar;
#[path = "baselines.rs"]
mod baselines;
#[path = "bench.rs"]
mod bench;
#[path = "block3d.rs"]
mod block3d;
#[path = "boundaries.rs"]
mod boundaries;
#[path = "case_reference.rs"]
mod case_reference;
#[path = "cli_items.rs"]
mod cli_items;
#[path = "energy.rs"]
mod energy;
#[path = "evp.rs"]
mod evp;
#[path = "fingerprint.rs"]
mod fingerprint;
#[path = "hostile.rs"]
mod hostile;
#[path = "hostile3.rs"]
mod hostile3;
#[path = "lamb.rs"]
mod lamb;
#[path = "ledger.rs"]
mod ledger;
#[path = "materials.rs"]
mod materials;
#[path = "monotone.rs"]
mod monotone;
#[path = "patch_load.rs"]
mod patch_load;
#[path = "properties.rs"]
mod properties;
#[path = "references.rs"]
mod references;
#[path = "regions.rs"]
mod regions;
#[path = "reliability.rs"]
mod reliability;
#[path = "run_api.rs"]
mod run_api;
#[path = "runs.rs"]
mod runs;
#[path = "smooth.rs"]
mod smooth;
#[path = "specimen.rs"]
mod specimen;
#[path = "strain.rs"]
mod strain;
#[path = "surfaces.rs"]
mod surfaces;
#[path = "vtu.rs"]
mod vtu;
