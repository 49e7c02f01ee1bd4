//! Exit statuses: 0 ok, 2 bad input (the message names the file or the
//! field), 1 internal error.

pub use toponav_eval::exit::BadInput;

/// Shorthand for a bad-input error.
pub fn bad(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(BadInput(msg.into()))
}

/// The exit status for an error: 2 when any cause is bad input (the same
/// rule as `toponav`'s, `toponav_eval::exit`), else 1.
pub fn code_for(e: &anyhow::Error) -> i32 {
    toponav_eval::exit::exit_status(e.chain())
}

/// One line: the outermost context followed by the causes, without repeats.
pub fn message(e: &anyhow::Error) -> String {
    toponav_eval::exit::one_line(e.chain())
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
