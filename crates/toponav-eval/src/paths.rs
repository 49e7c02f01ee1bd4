//! Where the shipped files are: a relative path (weights, models,
//! reports) is looked up in the working folder, then in the repository.

use std::path::{Path, PathBuf};

/// Resolves a weights path: as given, else relative to the repository root.
pub fn resolve(path: &str) -> PathBuf {
    let p = PathBuf::from(path);
    if p.is_absolute() || p.exists() {
        return p;
    }
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(&p);
    if repo.exists() {
        repo
    } else {
        p
    }
}
