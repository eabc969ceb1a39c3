//! [`Terminal`]: the command's [`Watch`] of a run: notes on stderr, progress
//! ([`crate::cli::progress`]), stop requests from the signal handlers ([`crate::cli::signals`]),
//! and the test hook `TSPH_TEST_ABORT_AFTER_STEP=N`, which simulates `kill -9` after step `N`:
//! abort, no cleanup, no flush (the tests of checkpoints and resumption use it).

use crate::cli::progress::Progress;
use tsph_host::error::Signal;
use tsph_host::run::Watch;

/// The command's watch of one run.
pub struct Terminal {
    progress: bool,
    bar: Option<Progress>,
    abort_after: Option<u64>,
}

impl Terminal {
    /// A watch that shows progress if `progress`.
    pub fn new(progress: bool) -> Terminal {
        let abort_after = std::env::var("TSPH_TEST_ABORT_AFTER_STEP").ok().and_then(|v| v.parse().ok());
        Terminal { progress, bar: None, abort_after }
    }
}

impl Watch for Terminal {
    fn note(&mut self, message: &str) {
        tsph_host::note!("{message}");
    }
    fn start(&mut self, first: u64, total: u64, dt: f64) {
        self.bar = Progress::new(total, first, dt, !self.progress);
    }
    fn stepped(&mut self, step: u64) {
        if self.abort_after == Some(step) {
            std::process::abort();
        }
        if let Some(p) = self.bar.as_mut() {
            p.step(step);
        }
    }
    fn stop(&mut self) -> Option<Signal> {
        crate::cli::signals::pending()
    }
    fn end(&mut self) {
        self.bar = None;
    }
}
