//! A progress bar for long sweeps: drawn on stderr once a sweep has run for a second, hidden
//! when stderr is not a terminal (indicatif's rule), cleared at the end.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// How long a sweep runs before its bar appears.
const DELAY: Duration = Duration::from_secs(1);

/// Counts the finished runs of any number of sweeps against one total.
pub struct SweepBar {
    bar: ProgressBar,
    start: Instant,
    shown: AtomicBool,
    done: AtomicU64,
}

impl SweepBar {
    /// A bar for `total` runs, labelled `what`; not drawn yet.
    pub fn new(what: &str, total: u64) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        if let Ok(style) =
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} simulations, {eta} left")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(what.to_string());
        SweepBar {
            bar,
            start: Instant::now(),
            shown: AtomicBool::new(false),
            done: AtomicU64::new(0),
        }
    }

    /// The sweeps' progress callback: `done > 0` means one more run has finished.
    pub fn update(&self, done: usize, _total: usize) {
        if done == 0 {
            return;
        }
        let n = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if self.start.elapsed() >= DELAY && !self.shown.swap(true, Ordering::Relaxed) {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        self.bar.set_position(n);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
