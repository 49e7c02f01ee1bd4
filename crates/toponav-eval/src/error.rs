//! Error type of the evaluation crate.

use std::path::PathBuf;

/// Errors raised by runs and evaluations.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A file the user gave is malformed (exit status 2).
    #[error("{}: {message}", path.display())]
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the field.
        message: String,
    },
    /// A value the user gave is invalid (exit status 2).
    #[error("{0}")]
    Invalid(String),
    /// The simulator refused (bad world, no path).
    #[error(transparent)]
    Sim(#[from] toponav_sim::SimError),
    /// A learner's files could not be written or read (`Learner::save`,
    /// `load`, `init_weights`).
    #[error(transparent)]
    Learn(#[from] toponav_learn::LearnError),
    /// Writing results failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl EvalError {
    /// Whether the error is the user's input (exit status 2) rather than internal (1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            EvalError::Io { .. } => false,
            EvalError::Learn(e) => e.is_bad_input(),
            _ => true,
        }
    }
}
