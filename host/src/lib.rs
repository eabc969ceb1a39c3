//! The std side of tsph: case files, runs, outputs. The physics lives in the `tsph` core.

/// Prints a line on stdout, as `println!`, but a closed stdout (`tsph run ... | head`) is not an
/// error: the line is dropped and the command goes on (its outputs on disk are what counts).
#[macro_export]
macro_rules! say {
    ($($t:tt)*) => { $crate::outputs::write::line(&mut ::std::io::stdout().lock(), format_args!($($t)*)) };
}

/// Prints a line on stderr, as `eprintln!`, never panicking on a closed stderr.
#[macro_export]
macro_rules! note {
    ($($t:tt)*) => { $crate::outputs::write::line(&mut ::std::io::stderr().lock(), format_args!($($t)*)) };
}

pub mod case;
pub mod error;
pub mod outputs;
pub mod run;
