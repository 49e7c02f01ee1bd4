//! Atomic file writes: temporary file, fsync, rename, fsync of the directory.

use crate::error::EvalError;
use std::path::Path;

/// Writes `bytes` to `path` so that a reader never sees half a file
/// ([`toponav_core::fsutil::write_atomic`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), EvalError> {
    toponav_core::fsutil::write_atomic(path, bytes).map_err(|source| EvalError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Serialises `value` as pretty JSON (with a trailing newline) atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), EvalError> {
    let mut s =
        serde_json::to_string_pretty(value).map_err(|e| EvalError::Invalid(e.to_string()))?;
    s.push('\n');
    write_atomic(path, s.as_bytes())
}
