//! SIGINT, SIGTERM and SIGHUP (a closed terminal): the first asks the run to stop after the
//! current step and keep its work (checkpoint, outputs, `summary.json` with `complete: false`); a
//! second one of any of them ends the process at once with the exit code of the signal received
//! (130 for INT, 143 for TERM, 129 for HUP).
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
    /// SIGHUP: exit code 129.
    Hup,
}

impl Signal {
    /// The name, as `kill -l` prints it with the `SIG` prefix.
    pub fn name(self) -> &'static str {
        match self {
            Signal::Int => "SIGINT",
            Signal::Term => "SIGTERM",
            Signal::Hup => "SIGHUP",
        }
    }
    /// The exit code of a process that stopped on this signal (128 + signal number).
    pub fn exit_code(self) -> u8 {
        match self {
            Signal::Int => 130,
            Signal::Term => 143,
            Signal::Hup => 129,
        }
    }
}

static FLAGS: OnceLock<[(Signal, Arc<AtomicBool>); 3]> = OnceLock::new();

/// Installs the handlers (once; later calls do nothing).
pub fn install() -> std::io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    use signal_hook::flag;
    if FLAGS.get().is_some() {
        return Ok(());
    }
    let flags = [Signal::Int, Signal::Term, Signal::Hup].map(|s| (s, Arc::new(AtomicBool::new(false))));
    let number = |s: Signal| match s {
        Signal::Int => SIGINT,
        Signal::Term => SIGTERM,
        Signal::Hup => SIGHUP,
    };
    for (sig, _) in &flags {
        // Registered first, so they see the flags as the earlier signals left them: nothing on
        // the first signal, an immediate exit on the second.
        for (_, f) in &flags {
            flag::register_conditional_shutdown(number(*sig), i32::from(sig.exit_code()), Arc::clone(f))?;
        }
    }
    for (sig, f) in &flags {
        flag::register(number(*sig), Arc::clone(f))?;
    }
    let _ = FLAGS.set(flags);
    Ok(())
}

/// The first stop request received, if any.
pub fn pending() -> Option<Signal> {
    FLAGS.get()?.iter().find(|(_, f)| f.load(Ordering::Relaxed)).map(|(s, _)| *s)
}
