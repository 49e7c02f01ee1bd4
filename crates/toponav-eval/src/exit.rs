//! Exit statuses of the programs (`toponav`, `toponav-ros2`): 0 ok, 2 bad
//! input (the message names the file or the field), 1 internal error, and
//! the one-line message printed for an error. Both binaries map their
//! `anyhow` chains through these, so they agree on what is bad input.

use crate::EvalError;
use std::error::Error;
use toponav_learn::LearnError;
use toponav_rosmap::MapError;
use toponav_sim::SimError;

/// A user-input error raised by a program itself (a bad flag value, a
/// parameter out of range and the like).
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl Error for BadInput {}

/// The exit status for an error given as its chain of causes (outermost
/// first): 2 when a cause is bad input, else 1.
pub fn exit_status<'a>(chain: impl IntoIterator<Item = &'a (dyn Error + 'static)>) -> i32 {
    for cause in chain {
        if cause.is::<BadInput>() || cause.is::<MapError>() || cause.is::<SimError>() {
            return 2;
        }
        if let Some(le) = cause.downcast_ref::<LearnError>() {
            return if le.is_bad_input() { 2 } else { 1 };
        }
        if let Some(ev) = cause.downcast_ref::<EvalError>() {
            return if ev.is_bad_input() { 2 } else { 1 };
        }
    }
    1
}

/// One line: the outermost context followed by the causes, each left out
/// when an earlier part already says it.
pub fn one_line<'a>(chain: impl IntoIterator<Item = &'a (dyn Error + 'static)>) -> String {
    let mut parts: Vec<String> = Vec::new();
    for c in chain {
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

    #[test]
    fn bad_input_anywhere_in_the_chain_is_status_2() {
        let bad = BadInput("--seed: not a number".into());
        let chain: Vec<&(dyn Error + 'static)> = vec![&bad];
        assert_eq!(exit_status(chain.iter().copied()), 2);
        let io = std::io::Error::other("disk full");
        assert_eq!(exit_status([&io as &(dyn Error + 'static)]), 1);
        let sim = SimError::Config {
            field: "sim.lidar.beams".into(),
            message: "must be in 1..=100000".into(),
        };
        let both: [&(dyn Error + 'static); 2] = [&io, &sim];
        assert_eq!(exit_status(both), 2);
        assert_eq!(
            one_line([&bad as &(dyn Error + 'static), &bad]),
            "--seed: not a number"
        );
    }
}
