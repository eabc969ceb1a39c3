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

/// A stop request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// SIGINT (Ctrl-C): exit code 130.
    Int,
    /// SIGTERM: exit code 143.
    Term,
    /// SIGHUP: exit code 129.
    Hup,
    /// SIGQUIT (Ctrl-\\): exit code 131.
    Quit,
    /// SIGUSR1: exit code 138.
    Usr1,
    /// SIGUSR2: exit code 140.
    Usr2,
    /// SIGALRM: exit code 142.
    Alrm,
    /// SIGXCPU (CPU time limit): exit code 152.
    Xcpu,
}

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

impl Signal {
    /// The name, as `kill -l` prints it with the `SIG` prefix.
    pub fn name(self) -> &'static str {
        match self {
            Signal::Int => "SIGINT",
            Signal::Term => "SIGTERM",
            Signal::Hup => "SIGHUP",
            Signal::Quit => "SIGQUIT",
            Signal::Usr1 => "SIGUSR1",
            Signal::Usr2 => "SIGUSR2",
            Signal::Alrm => "SIGALRM",
            Signal::Xcpu => "SIGXCPU",
        }
    }
    /// The signal's number.
    fn number(self) -> i32 {
        use signal_hook::consts::*;
        match self {
            Signal::Int => SIGINT,
            Signal::Term => SIGTERM,
            Signal::Hup => SIGHUP,
            Signal::Quit => SIGQUIT,
            Signal::Usr1 => SIGUSR1,
            Signal::Usr2 => SIGUSR2,
            Signal::Alrm => SIGALRM,
            Signal::Xcpu => SIGXCPU,
        }
    }
    /// The exit code of a process that stopped on this signal (128 + signal number).
    pub fn exit_code(self) -> u8 {
        u8::try_from(128 + self.number()).unwrap_or(u8::MAX)
    }
}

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
