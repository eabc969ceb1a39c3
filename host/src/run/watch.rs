//! [`Watch`]: what the caller of a run hears between steps, and how it asks the run to stop. The
//! run library prints nothing, installs no signal handler and never ends the process: the `tsph`
//! command passes a watch that shows progress, prints the notes and polls its signal handlers
//! (`cli::watch` of the binary); a library user passes [`Silent`] or its own.

use crate::error::Signal;

/// The caller's side of a run. Every method has a default that does nothing.
pub trait Watch {
    /// A note for the user (a resumed run, a stale lock taken over, a replay).
    fn note(&mut self, _message: &str) {}
    /// The run is about to take steps `first + 1 ..= total` of `dt` [s] each.
    fn start(&mut self, _first: u64, _total: u64, _dt: f64) {}
    /// Step `step` is taken, recorded and, if due, checkpointed.
    fn stepped(&mut self, _step: u64) {}
    /// A stop request, asked after each step but the last: the run writes a checkpoint and its
    /// outputs and ends with [`crate::error::RunError::Interrupted`] carrying it.
    fn stop(&mut self) -> Option<Signal> {
        None
    }
    /// The run has taken its last step (or stopped).
    fn end(&mut self) {}
}

/// A watch that hears nothing and never asks to stop.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Watch for Silent {}
