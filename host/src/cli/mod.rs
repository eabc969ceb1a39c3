//! The command layer: the `paper` and `bench` subcommands, progress on stderr ([`progress`]) and
//! the signal handlers ([`signals`]). The top floor: nothing below imports it.

pub mod bench;
pub mod paper;
pub mod progress;
pub mod signals;
pub mod watch;
