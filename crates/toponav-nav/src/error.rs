//! Error type of the navigation crate.

/// Errors raised by the navigation components.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NavError {
    /// A configuration value is outside its documented range.
    #[error("invalid config field `{field}`: {message}")]
    InvalidConfig {
        /// Name of the offending field (as spelled in the serde config).
        field: &'static str,
        /// What was expected.
        message: String,
    },
}

impl NavError {
    /// Shorthand for [`NavError::InvalidConfig`].
    pub(crate) fn config(field: &'static str, message: impl Into<String>) -> Self {
        NavError::InvalidConfig {
            field,
            message: message.into(),
        }
    }
}

/// `Ok` when `x` is finite and > 0, else a config error naming `field`.
pub(crate) fn positive(field: &'static str, x: f64) -> Result<(), NavError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(NavError::config(
            field,
            format!("must be finite and > 0, got {x}"),
        ))
    }
}

/// `Ok` when `x` is finite and >= 0, else a config error naming `field`.
pub(crate) fn non_negative(field: &'static str, x: f64) -> Result<(), NavError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(NavError::config(
            field,
            format!("must be finite and >= 0, got {x}"),
        ))
    }
}
