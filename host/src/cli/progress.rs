//! Progress of a run, on stderr only (never in a data file).
//!
//! On a terminal: a bar with the step, simulated time, percentage, steps per second and the
//! estimated time left, shown once the run has lasted a second and cleared at its end. Otherwise
//! (a log file, a pipe): a line at each tenth of the run, once the run has lasted a second.
//! `tsph run --quiet` shows neither.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Percent of the run between two lines when stderr is not a terminal.
pub const LINE_EVERY_PERCENT: u64 = 10;

const DELAY: Duration = Duration::from_secs(1);

/// Reports the steps of one run.
pub struct Progress {
    total: u64,
    first: u64,
    dt: f64,
    start: Instant,
    bar: Option<ProgressBar>,
    tty: bool,
    next_line: u64,
}

impl Progress {
    /// A reporter for steps `first..total` of `dt` each; `None` if `quiet`.
    pub fn new(total: u64, first: u64, dt: f64, quiet: bool) -> Option<Progress> {
        if quiet || total == 0 {
            return None;
        }
        let tty = std::io::stderr().is_terminal();
        let pct = first.saturating_mul(100) / total;
        Some(Progress {
            total,
            first,
            dt,
            start: Instant::now(),
            bar: None,
            tty,
            next_line: (pct / LINE_EVERY_PERCENT + 1) * LINE_EVERY_PERCENT,
        })
    }

    /// Step `n` is done.
    pub fn step(&mut self, n: u64) {
        let el = self.start.elapsed();
        if el < DELAY {
            return;
        }
        let rate = (n - self.first) as f64 / el.as_secs_f64();
        let left = (self.total - n) as f64 / rate.max(1e-300);
        let what = format!(
            "step {n}/{}, t = {:.4e} s, {rate:.0} steps/s, about {left:.0} s left",
            self.total,
            n as f64 * self.dt
        );
        if self.tty {
            let bar = self.bar.get_or_insert_with(|| {
                let b = ProgressBar::with_draw_target(Some(self.total), ProgressDrawTarget::stderr());
                let style = ProgressStyle::with_template("[{bar:30}] {percent:>3}% {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> ");
                b.set_style(style);
                b
            });
            bar.set_position(n);
            bar.set_message(what);
        } else {
            let pct = n.saturating_mul(100) / self.total;
            if pct >= self.next_line && n < self.total {
                self.next_line = (pct / LINE_EVERY_PERCENT + 1) * LINE_EVERY_PERCENT;
                tsph_host::note!("progress: {pct:>3}% {what}");
            }
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}
