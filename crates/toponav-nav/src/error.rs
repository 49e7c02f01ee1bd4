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

/// Checks shared by the config tests.
#[cfg(test)]
pub(crate) mod testing {
    use super::NavError;
    use serde::{de::DeserializeOwned, Serialize};
    use std::fmt::Debug;

    /// The field a failed `validate` names; panics on anything else.
    pub(crate) fn bad_field(r: Result<(), NavError>) -> &'static str {
        match r {
            Err(NavError::InvalidConfig { field, .. }) => field,
            other => panic!("expected an error, got {other:?}"),
        }
    }

    /// The default config survives a round trip through JSON, and a config
    /// with the unknown field of `unknown_json` is rejected.
    pub(crate) fn assert_serde_round_trip<T>(unknown_json: &str)
    where
        T: Serialize + DeserializeOwned + Default + PartialEq + Debug,
    {
        assert!(
            serde_json::from_str::<T>(unknown_json).is_err(),
            "{unknown_json} was accepted"
        );
        let back: T = serde_json::from_str(&serde_json::to_string(&T::default()).unwrap()).unwrap();
        assert_eq!(back, T::default());
    }
}
