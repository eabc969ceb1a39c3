//! The std side of tsph: case files, runs, outputs. The physics lives in the `tsph` core.

pub mod analytic;
pub mod bar;
pub mod bench;
pub mod case;
pub mod checkpoint;
pub mod energy;
pub mod faces;
pub mod metrics;
pub mod output;
pub mod paper;
pub mod par;
pub mod run;
pub mod setup;
pub mod specimen;
pub mod svg;
