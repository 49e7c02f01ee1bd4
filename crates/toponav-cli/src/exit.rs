//! Mapping errors to exit statuses (2 bad input, 1 internal) and one-line
//! messages: `toponav_eval::exit`, shared with `toponav-ros2`.

pub use toponav_eval::exit::BadInput;

/// Shorthand for a bad-input error.
pub fn bad(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(BadInput(msg.into()))
}

/// Exit status for an error.
pub fn code_for(e: &anyhow::Error) -> i32 {
    toponav_eval::exit::exit_status(e.chain())
}

/// One-line message: the outermost context followed by the causes.
pub fn message(e: &anyhow::Error) -> String {
    toponav_eval::exit::one_line(e.chain())
}
