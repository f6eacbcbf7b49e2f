//! The progress bar a long command shows, with Ctrl-C and the drive's notes: the
//! [`Watch`] every command hands to `drive`.

use super::interrupt;
use crate::drive::Watch;
use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar of simulated time (hidden with `quiet`); Ctrl-C stops the drive after its
/// current stretch once [`interrupt::install`] has run (`interruptible`), else it
/// ends the program at once as usual.
pub struct Progress {
    pub bar: ProgressBar,
}

impl Progress {
    pub fn new(quiet: bool) -> Self {
        let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(0) };
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {percent:>3} %  t = {msg}  eta {eta}")
                .expect("a valid progress template"),
        );
        Self { bar }
    }

    /// The bar, with Ctrl-C and SIGTERM stopping the drive after the file it writes
    /// (the commands that write many files: docs in cli/interrupt.rs).
    pub fn interruptible(quiet: bool) -> Self {
        interrupt::install();
        Self::new(quiet)
    }
}

impl Watch for Progress {
    fn progress(&mut self, done: f64, total: f64, time: f64) {
        // The bar counts microseconds of simulated time.
        let us = |s: f64| (s * 1e6).round() as u64;
        self.bar.set_length(us(total));
        self.bar.set_position(us(done));
        self.bar.set_message(format!("{time:.4} s of {:.4} s", time - done + total));
    }
    fn interrupted(&self) -> bool {
        interrupt::requested()
    }
    fn note(&mut self, line: &str) {
        self.bar.suspend(|| note!("{line}"));
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}
