//! Exit statuses: 0 ok, 2 bad input (the message names the file or the
//! field), 1 internal error.

use toponav_eval::EvalError;
use toponav_sim::SimError;

/// A user-input error (bad flag, parameter file, map file, topic name).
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

/// The exit status for an error: 2 when any cause is bad input, else 1.
pub fn code_for(e: &anyhow::Error) -> i32 {
    for cause in e.chain() {
        if cause.is::<BadInput>() || cause.is::<SimError>() {
            return 2;
        }
        if let Some(ev) = cause.downcast_ref::<EvalError>() {
            return if ev.is_bad_input() { 2 } else { 1 };
        }
    }
    1
}

/// One line: the outermost context followed by the causes, without repeats.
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

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    #[test]
    fn bad_input_maps_to_2_and_the_rest_to_1() {
        let e = Err::<(), _>(bad("--seed: not a number")).context("parsing flags");
        let e = e.expect_err("an error");
        assert_eq!(code_for(&e), 2);
        assert_eq!(message(&e), "parsing flags: --seed: not a number");
        assert_eq!(code_for(&anyhow::anyhow!("socket failed")), 1);
    }
}
