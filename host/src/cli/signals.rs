//! SIGINT, SIGTERM and SIGHUP (a closed terminal), and the other signals whose default action
//! would end the process (SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGXCPU: a batch system's CPU limit,
//! a stray `kill -USR1`): the first asks the run to stop after the current step and keep its work
//! (checkpoint, outputs, `summary.json` with `complete: false`); a second one of any of them ends
//! the process at once with the exit code of the signal received (128 + its number: 130 for INT,
//! 143 for TERM, 129 for HUP, 131 QUIT, 138 USR1, 140 USR2, 142 ALRM, 152 XCPU). SIGKILL and
//! SIGSTOP cannot be caught; SIGPIPE is a closed output, handled where the output is written.
//!
//! [`install`] is called by the `tsph` binary only: a library user who never calls it keeps the
//! default dispositions, and [`pending`] then never reports a signal.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

pub use tsph_host::error::Signal;

/// Every signal handled, in the order [`pending`] reports them.
const ALL: [Signal; 8] = [
    Signal::Int,
    Signal::Term,
    Signal::Hup,
    Signal::Quit,
    Signal::Usr1,
    Signal::Usr2,
    Signal::Alrm,
    Signal::Xcpu,
];

static FLAGS: OnceLock<[(Signal, Arc<AtomicBool>); ALL.len()]> = OnceLock::new();

/// Installs the handlers (once; later calls do nothing).
pub fn install() -> std::io::Result<()> {
    use signal_hook::flag;
    if FLAGS.get().is_some() {
        return Ok(());
    }
    let flags = ALL.map(|s| (s, Arc::new(AtomicBool::new(false))));
    let number = |s: Signal| s.number();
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
