//! Progress lines of long runs on stderr: a line rewritten in place on a terminal, otherwise
//! a plain line every [`PLAIN_EVERY_S`] seconds. Nothing is printed for a run that ends within
//! [`FIRST_AFTER_S`] seconds, so short runs and tests stay quiet.

use std::io::{IsTerminal, Write};
use std::time::Instant;

/// Seconds of wall time before the first progress line.
pub const FIRST_AFTER_S: f64 = 2.0;
/// Seconds between two plain (non-terminal) progress lines.
pub const PLAIN_EVERY_S: f64 = 10.0;

/// Throttled progress reporter for a run of known maximum length.
pub struct Meter {
    what: &'static str,
    start: Instant,
    last: f64,
    terminal: bool,
    drawn: bool,
}

impl Meter {
    /// A meter labelled `what` (e.g. "collide"), started now.
    pub fn new(what: &'static str) -> Self {
        Meter {
            what,
            start: Instant::now(),
            last: 0.0,
            terminal: std::io::stderr().is_terminal(),
            drawn: false,
        }
    }

    /// Report `done` of at most `total` steps, with a short state text.
    pub fn update(&mut self, done: u64, total: u64, state: &str) {
        let el = self.start.elapsed().as_secs_f64();
        let every = if self.terminal { 0.5 } else { PLAIN_EVERY_S };
        if el < FIRST_AFTER_S || (self.drawn && el - self.last < every) {
            return;
        }
        self.last = el;
        self.drawn = true;
        let rate = done as f64 / el;
        let line = format!(
            "{}: step {done} of at most {total} ({:.0} steps/s, {el:.0} s elapsed): {state}",
            self.what, rate
        );
        let mut err = std::io::stderr();
        if self.terminal {
            let _ = write!(err, "\r{line:<100}");
        } else {
            let _ = writeln!(err, "{line}");
        }
    }

    /// End the in-place line (if one was drawn).
    pub fn finish(&mut self) {
        if self.terminal && self.drawn {
            let _ = writeln!(std::io::stderr());
        }
    }
}
