//! Mapping errors to exit statuses: 2 for bad input, 1 for internal errors.

use toponav_eval::EvalError;
use toponav_rosmap::MapError;
use toponav_sim::SimError;

/// A user-input error raised by the CLI itself (bad flag values and the like).
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for BadInput {}

/// Shorthand for a bad-input error.
pub fn bad(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(BadInput(msg.into()))
}

/// Exit status for an error.
pub fn code_for(e: &anyhow::Error) -> i32 {
    for cause in e.chain() {
        if cause.is::<BadInput>() || cause.is::<MapError>() || cause.is::<SimError>() {
            return 2;
        }
        if let Some(le) = cause.downcast_ref::<toponav_learn::LearnError>() {
            return if le.is_bad_input() { 2 } else { 1 };
        }
        if let Some(ev) = cause.downcast_ref::<EvalError>() {
            return if ev.is_bad_input() { 2 } else { 1 };
        }
    }
    1
}

/// One-line message: the outermost context followed by the causes.
pub fn message(e: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for c in e.chain() {
        let s = c.to_string();
        if !parts.iter().any(|p| p.contains(&s)) {
            parts.push(s);
        }
    }
    parts.join(": ")
}
