//! Errors of the learning crate.

use thiserror::Error;

/// Everything that can go wrong while loading, training or running a model.
#[derive(Debug, Error)]
pub enum LearnError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What happened.
        message: String,
    },
    /// A file was read but its content is wrong (bad magic, truncated,
    /// shapes that do not fit the model, NaN, unknown keys).
    #[error("{path}: {field}: {message}")]
    BadFile {
        /// The file.
        path: String,
        /// The field, tensor or key at fault.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A configuration value is out of range.
    #[error("{field}: {message}")]
    Config {
        /// The field, dotted (`detector.windows.widths`).
        field: String,
        /// What is wrong.
        message: String,
    },
}

impl LearnError {
    /// Whether this error comes from user input (exit status 2).
    pub fn is_bad_input(&self) -> bool {
        matches!(self, LearnError::BadFile { .. } | LearnError::Config { .. })
    }
}
