//! How a run fails ([`RunError`]), shared by the driver ([`crate::run`]) and the writers it
//! calls ([`crate::specimen`], [`crate::block`], [`crate::folder`], ...), which do not import the
//! driver.

use crate::case::InputError;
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
    Interrupted(crate::signals::Signal, String),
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

pub(crate) fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(format!("cannot write {}: {e}", path.display()))
}
