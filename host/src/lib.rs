//! The std side of tsph: case files, runs, outputs. The physics lives in the `tsph` core.

/// Prints a line on stdout, as `println!`, but a closed stdout (`tsph run ... | head`) is not an
/// error: the line is dropped and the command goes on (its outputs on disk are what counts).
#[macro_export]
macro_rules! say {
    ($($t:tt)*) => { $crate::output::line(&mut ::std::io::stdout().lock(), format_args!($($t)*)) };
}

/// Prints a line on stderr, as `eprintln!`, never panicking on a closed stderr.
#[macro_export]
macro_rules! note {
    ($($t:tt)*) => { $crate::output::line(&mut ::std::io::stderr().lock(), format_args!($($t)*)) };
}

pub mod alloc;
pub mod analytic;
pub mod bar;
pub mod bench;
pub mod block;
pub mod case;
pub mod check;
pub mod checkpoint;
pub mod folder;
pub mod energy;
pub mod error;
pub mod faces;
pub mod guard;
pub mod metrics;
pub mod output;
pub mod paper;
pub mod progress;
pub mod raster;
pub mod reference;
pub mod regions;
pub mod par;
pub mod run;
pub mod setup;
pub mod shipped;
pub mod signals;
pub mod snapshot;
pub mod specimen;
pub mod summary;
pub mod svg;
pub mod vtu;
