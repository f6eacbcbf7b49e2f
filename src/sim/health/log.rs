//! The summaries of every step since the last check, so the rules are judged at the
//! step that breaks them and not only at output times (docs/health.md, "Where it
//! runs"). Both solvers keep one: the CPU adds each step's [`Summary`], the GPU reads
//! back its per-step `health` results in blocks.

use super::Summary;

/// At most this many summaries wait for a check. A drive checks at least every
/// [`CHECK_EVERY`] steps; a caller that steps without checking (a benchmark) keeps the
/// earliest: the first broken step is the one a check must name.
pub const CAPACITY: usize = 1 << 16;
/// A drive checks at least this often, in steps, so its log never fills.
pub const CHECK_EVERY: u64 = (CAPACITY / 2) as u64;

#[derive(Clone, Debug, Default)]
pub struct HealthLog {
    entries: Vec<Summary>,
    /// Whether summaries were left out since the last [`HealthLog::take`].
    full: bool,
}

impl HealthLog {
    pub fn push(&mut self, s: Summary) {
        if self.entries.len() < CAPACITY {
            self.entries.push(s);
        } else {
            self.full = true;
        }
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The summaries in step order, emptying the log, and whether later ones were
    /// left out (then the last is not the current state's).
    pub fn take(&mut self) -> (Vec<Summary>, bool) {
        (std::mem::take(&mut self.entries), std::mem::take(&mut self.full))
    }
}
