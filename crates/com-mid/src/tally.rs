//! Test support (compiled for tests only): the property tests' discard tally.
//!
//! The Lyapunov property tests draw their cases in an explicit loop from a seeded proptest runner rather than
//! through `proptest!`, whose `prop_assume!` discards silently (up to `max_global_rejects`). Each test counts
//! the cases it draws and the ones it discards, by reason, prints the counts with its measured margins, and
//! fails when more than [`MAX_DISCARDED_FRACTION`] of the drawn cases are discarded. The runner is
//! deterministic, so a failure names the case and reproduces.
//!
//! Shared with the integration tests through `#[path = "../src/tally.rs"]`; each test target uses a subset.
#![allow(dead_code)]

use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

/// The largest fraction of drawn cases a property test may discard (10 %).
pub const MAX_DISCARDED_FRACTION: f64 = 0.10;

/// Drawn and discarded cases of one property test, and the numbers it reports.
pub struct Tally {
    test: &'static str,
    runner: TestRunner,
    drawn: usize,
    discarded: Vec<(&'static str, usize)>,
    notes: Vec<String>,
}

impl Tally {
    /// A tally for `test`, drawing from proptest's deterministic runner.
    pub fn new(test: &'static str) -> Self {
        Self {
            test,
            runner: TestRunner::deterministic(),
            drawn: 0,
            discarded: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Draws one case from `strategy` and counts it.
    pub fn draw<S: Strategy>(&mut self, strategy: &S) -> S::Value {
        self.drawn += 1;
        strategy
            .new_tree(&mut self.runner)
            .expect("the strategies of these tests never reject")
            .current()
    }

    /// Counts the current case as discarded for `reason`.
    pub fn discard(&mut self, reason: &'static str) {
        match self.discarded.iter_mut().find(|(r, _)| *r == reason) {
            Some((_, n)) => *n += 1,
            None => self.discarded.push((reason, 1)),
        }
    }

    /// Adds a measured number to the report.
    pub fn note(&mut self, line: String) {
        self.notes.push(line);
    }

    /// The number of discarded cases.
    pub fn discarded(&self) -> usize {
        self.discarded.iter().map(|(_, n)| n).sum()
    }

    /// Prints the report and fails if more than [`MAX_DISCARDED_FRACTION`] of the drawn cases were discarded.
    pub fn finish(self) {
        let d = self.discarded();
        let report = format!(
            "{}: drawn {}, kept {}, discarded {} ({:.1} %, limit {:.0} %) {:?}{}",
            self.test,
            self.drawn,
            self.drawn - d,
            d,
            100.0 * d as f64 / self.drawn.max(1) as f64,
            100.0 * MAX_DISCARDED_FRACTION,
            self.discarded,
            self.notes
                .iter()
                .map(|n| format!("\n  {n}"))
                .collect::<String>()
        );
        println!("{report}");
        assert!(self.drawn > 0, "{}: no case drawn", self.test);
        assert!(
            d as f64 <= MAX_DISCARDED_FRACTION * self.drawn as f64,
            "too many discarded cases: {report}"
        );
    }
}
