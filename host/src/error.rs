//! How a run fails ([`RunError`]), shared by the driver ([`crate::run`]) and the writers it
//! calls ([`crate::outputs::specimen`], [`crate::outputs::block`], [`crate::run::folder`], ...), which do not import the
//! driver.

use crate::case::file::InputError;
use std::path::Path;

/// How a run failed.
#[derive(Debug)]
pub enum RunError {
    /// Bad input (exit code 2).
    Input(InputError),
    /// The computation failed (exit code 1); outputs up to the last good step are written.
    Numerical(String),
    /// An output could not be written (exit code 1).
    Io(String),
    /// Stopped by SIGINT, SIGTERM or SIGHUP after a checkpoint and every output were written
    /// (exit code 130, 143 or 129).
    Interrupted(Signal, String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Input(e) => write!(f, "{e}"),
            RunError::Numerical(m) | RunError::Io(m) | RunError::Interrupted(_, m) => write!(f, "{m}"),
        }
    }
}

impl From<InputError> for RunError {
    fn from(e: InputError) -> Self {
        RunError::Input(e)
    }
}

/// Maps an I/O error writing `path` to [`RunError::Io`] naming the file.
pub fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(format!("cannot write {}: {e}", path.display()))
}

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
    pub fn number(self) -> i32 {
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
