//! The command layer (a module of the `tsph` binary, not of the library): the `paper` and `bench` subcommands, progress on stderr ([`progress`]) and
//! the signal handlers ([`signals`]). The top floor: nothing below imports it.

pub mod bench;
pub mod paper;
pub mod progress;
pub mod signals;
pub mod watch;
