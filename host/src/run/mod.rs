//! The run layer: drives the core over a validated case ([`drive`]), in workspaces sized for it
//! ([`alloc`], [`par`]), with the blow-up guard ([`guard`]), the energy ledger ([`energy`]),
//! checkpoints ([`checkpoint`]) and the checks of a resume ([`resume`]), the output folder's
//! rules ([`folder`]), the dry run ([`check`]), the caller's [`Watch`] of a run ([`watch`]) and a
//! run its caller owns ([`owned`]). Prints nothing. Imports the case and outputs layers, never
//! the command.

pub mod alloc;
pub mod check;
pub mod checkpoint;
pub mod drive;
pub mod energy;
pub mod folder;
pub mod guard;
pub mod owned;
pub mod par;
pub mod resume;
pub mod session;
pub mod stepper;
pub mod watch;

pub use drive::*;
pub use owned::OwnedRun;
pub use session::Run;
pub use watch::{Silent, Watch};
