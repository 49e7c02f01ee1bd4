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
    /// A configuration value is out of its range (exit status 2); the
    /// message names the section and field (`teach.duration_s: ...`).
    #[error("{message}")]
    Config {
        /// What is wrong, naming the field.
        message: String,
    },
    /// A command-line option or plan entry is out of its range (exit
    /// status 2); the message names the option (`--scenarios: ...`).
    #[error("{message}")]
    Argument {
        /// What is wrong, naming the option.
        message: String,
    },
    /// No built-in or registered method has this name (exit status 2).
    #[error("unknown method `{name}`; known methods: {known}")]
    UnknownMethod {
        /// The name asked for.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// The method has no learned weights (exit status 2).
    #[error("`{method}` is not a learned method; learned methods: {known}")]
    NotLearned {
        /// The name asked for.
        method: String,
        /// The learned methods' names, comma-separated.
        known: String,
    },
    /// A method's agent could not be built from the configuration (exit
    /// status 2).
    #[error("{method}: {message}")]
    Method {
        /// The method's name.
        method: String,
        /// What its constructor said.
        message: String,
    },
    /// A user's method could not be registered, or its agent does not
    /// answer to the registered name (exit status 2).
    #[error("{message}")]
    Registration {
        /// What is wrong with the name.
        message: String,
    },
    /// An agent refused the prior traversal or prior map of a world (exit
    /// status 2).
    #[error("{world}: {source}")]
    AgentRefused {
        /// The world's name.
        world: String,
        /// Why the agent refused.
        source: toponav_core::AgentError,
    },
    /// The prior topological map of a world could not be built from its
    /// teach traversal (exit status 2).
    #[error("{world}: prior map: {message}")]
    PriorMap {
        /// The world's name.
        world: String,
        /// What the map builder said.
        message: String,
    },
    /// The worker threads could not be started (exit status 2: fewer
    /// `--jobs` may do).
    #[error("cannot start {jobs} threads: {message}")]
    Threads {
        /// Threads asked for.
        jobs: usize,
        /// What the thread pool said.
        message: String,
    },
    /// A chart or animation cannot be drawn as asked (exit status 2).
    #[error("{message}")]
    Render {
        /// What is wrong, naming the picture.
        message: String,
    },
    /// A record could not be encoded (internal, exit status 1).
    #[error("cannot encode: {message}")]
    Encode {
        /// What the encoder said.
        message: String,
    },
    /// The harness broke one of its own invariants (internal, exit status
    /// 1): a bug to report.
    #[error("{message}")]
    Internal {
        /// What went wrong.
        message: String,
    },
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
            EvalError::Io { .. } | EvalError::Encode { .. } | EvalError::Internal { .. } => false,
            EvalError::Learn(e) => e.is_bad_input(),
            _ => true,
        }
    }
}
