//! SIGINT and SIGTERM: the first asks the run to stop after the current step and keep its work
//! (checkpoint, outputs, `summary.json` with `complete: false`); a second one of either kind ends
//! the process at once with the exit code of the signal received (130 for INT, 143 for TERM).
//!
//! [`install`] is called by the `tsph` binary only: a library user who never calls it keeps the
//! default dispositions, and [`pending`] then never reports a signal.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

/// A stop request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// SIGINT (Ctrl-C): exit code 130.
    Int,
    /// SIGTERM: exit code 143.
    Term,
}

impl Signal {
    /// The name, as `kill -l` prints it with the `SIG` prefix.
    pub fn name(self) -> &'static str {
        match self {
            Signal::Int => "SIGINT",
            Signal::Term => "SIGTERM",
        }
    }
    /// The exit code of a process that stopped on this signal (128 + signal number).
    pub fn exit_code(self) -> u8 {
        match self {
            Signal::Int => 130,
            Signal::Term => 143,
        }
    }
}

static FLAGS: OnceLock<(Arc<AtomicBool>, Arc<AtomicBool>)> = OnceLock::new();

/// Installs the handlers (once; later calls do nothing).
pub fn install() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    use signal_hook::flag;
    if FLAGS.get().is_some() {
        return Ok(());
    }
    let int = Arc::new(AtomicBool::new(false));
    let term = Arc::new(AtomicBool::new(false));
    for (sig, code) in [(SIGINT, 130), (SIGTERM, 143)] {
        // Registered first, so they see the flags as the earlier signals left them: nothing on
        // the first signal, an immediate exit on the second.
        flag::register_conditional_shutdown(sig, code, Arc::clone(&int))?;
        flag::register_conditional_shutdown(sig, code, Arc::clone(&term))?;
    }
    flag::register(SIGINT, Arc::clone(&int))?;
    flag::register(SIGTERM, Arc::clone(&term))?;
    let _ = FLAGS.set((int, term));
    Ok(())
}

/// The first stop request received, if any.
pub fn pending() -> Option<Signal> {
    let (int, term) = FLAGS.get()?;
    if int.load(Ordering::Relaxed) {
        Some(Signal::Int)
    } else if term.load(Ordering::Relaxed) {
        Some(Signal::Term)
    } else {
        None
    }
}
