//! The outputs layer: files written atomically ([`write`]), the writers of each geometry kind
//! ([`bar`], [`specimen`], [`block`], [`vtu`]), plots ([`svg`], [`raster`]), the picture of the body ([`picture`]), error figures against
//! exact solutions ([`analytic`], [`metrics`]) and the `summary.json` schema ([`summary`]).
//! Imports the case layer and [`crate::error`], never the run layer.

pub mod analytic;
pub mod bar;
pub mod kind;
pub mod block;
pub mod metrics;
pub mod picture;
pub mod raster;
pub mod snapshot;
pub mod specimen;
pub mod strain;
pub mod summary;
pub mod svg;
pub mod vtu;
pub mod write;
