//! Rate-limited warnings on stderr: a malformed message arriving at 40 Hz
//! gives one line every few seconds with a count, not 40 lines a second.

use std::collections::HashMap;
use std::time::{Duration, Instant};

/// Warnings keyed by a short name (for example `"scan"`).
#[derive(Debug)]
pub struct Warnings {
    who: &'static str,
    every: Duration,
    last: HashMap<&'static str, (Instant, u64)>,
}

impl Warnings {
    /// Warnings printed as `[who] warning: ...`, at most one per key per `every`.
    pub fn new(who: &'static str, every: Duration) -> Self {
        Self {
            who,
            every,
            last: HashMap::new(),
        }
    }

    /// Prints `msg()` unless `key` printed less than `every` ago (then it is
    /// counted and the count is shown with the next line). Returns whether
    /// it printed.
    pub fn warn(&mut self, key: &'static str, msg: impl FnOnce() -> String) -> bool {
        let now = Instant::now();
        match self.last.get_mut(key) {
            Some((t, n)) if now.duration_since(*t) < self.every => {
                *n += 1;
                false
            }
            Some((t, n)) => {
                let extra = if *n > 0 {
                    format!(" ({} more like this since the last report)", n)
                } else {
                    String::new()
                };
                eprintln!("[{}] warning: {}{extra}", self.who, msg());
                *t = now;
                *n = 0;
                true
            }
            None => {
                eprintln!("[{}] warning: {}", self.who, msg());
                self.last.insert(key, (now, 0));
                true
            }
        }
    }

    /// Prints an informational line (never rate limited).
    pub fn info(&self, msg: &str) {
        eprintln!("[{}] {msg}", self.who);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeats_within_the_period_are_counted_not_printed() {
        let mut w = Warnings::new("test", Duration::from_secs(60));
        assert!(w.warn("scan", || "first".into()));
        assert!(!w.warn("scan", || "second".into()));
        assert!(w.warn("odom", || "other key".into()));
        let mut w = Warnings::new("test", Duration::ZERO);
        assert!(w.warn("scan", || "a".into()));
        assert!(w.warn("scan", || "b".into()));
    }
}
