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
    let mut s = serde_json::to_string_pretty(value).map_err(|e| EvalError::Encode {
        message: e.to_string(),
    })?;
    s.push('\n');
    write_atomic(path, s.as_bytes())
}

/// Fsyncs a folder (so renames inside it survive a crash); file systems
/// that cannot are not an error.
fn sync_dir(dir: &Path) {
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Writes folder `parent/name` as one unit, for files that are read as a
/// set (a checkpoint, a model's weight files): `fill` writes them into a
/// fresh `name.new/` (each file atomically, so each is fsynced), which then
/// replaces `name/` by two renames (the previous `name/` is kept as
/// `name.old/` until the new one is in place) and the parent is fsynced.
/// A crash at any point leaves `name/` complete, or, between the two
/// renames, no `name/` but a complete `name.old/`: [`find_dir`] returns
/// whichever is there. A reader never mixes files of two writes.
pub fn write_dir_atomic(
    parent: &Path,
    name: &str,
    fill: impl FnOnce(&Path) -> Result<(), EvalError>,
) -> Result<(), EvalError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| EvalError::Io { path, source }
    };
    let (new, cur, old) = (
        parent.join(format!("{name}.new")),
        parent.join(name),
        parent.join(format!("{name}.old")),
    );
    std::fs::create_dir_all(parent).map_err(io(parent))?;
    // A `name.new/` left by a crash is incomplete: start it afresh.
    if new.exists() {
        std::fs::remove_dir_all(&new).map_err(io(&new))?;
    }
    std::fs::create_dir(&new).map_err(io(&new))?;
    fill(&new)?;
    sync_dir(&new);
    if cur.exists() {
        // `name/` is complete, so a `name.old/` is stale (or half removed).
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(io(&old))?;
        }
        std::fs::rename(&cur, &old).map_err(io(&cur))?;
    }
    // Without `name/`, a `name.old/` is the complete copy: kept until here.
    std::fs::rename(&new, &cur).map_err(io(&new))?;
    sync_dir(parent);
    if old.exists() {
        std::fs::remove_dir_all(&old).map_err(io(&old))?;
    }
    Ok(())
}

/// The complete copy of a folder written by [`write_dir_atomic`]:
/// `parent/name/`, or `parent/name.old/` when a crash came between the two
/// renames; `None` when neither exists.
pub fn find_dir(parent: &Path, name: &str) -> Option<std::path::PathBuf> {
    [name.to_string(), format!("{name}.old")]
        .into_iter()
        .map(|n| parent.join(n))
        .find(|d| d.is_dir())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("toponav-io-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn fill(v: &'static str) -> impl FnOnce(&Path) -> Result<(), EvalError> {
        move |d: &Path| {
            write_atomic(&d.join("a"), v.as_bytes())?;
            write_atomic(&d.join("b"), v.as_bytes())
        }
    }

    #[test]
    fn a_folder_is_replaced_as_a_whole() {
        let d = scratch("swap");
        write_dir_atomic(&d, "ck", fill("one")).unwrap();
        write_dir_atomic(&d, "ck", fill("two")).unwrap();
        assert_eq!(std::fs::read(d.join("ck/a")).unwrap(), b"two");
        assert_eq!(std::fs::read(d.join("ck/b")).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["ck"], "left behind: {names:?}");
        // A failed fill leaves the previous folder in place.
        let e = write_dir_atomic(&d, "ck", |_| {
            Err(EvalError::Argument {
                message: "no".into(),
            })
        });
        assert!(e.is_err());
        assert_eq!(std::fs::read(d.join("ck/a")).unwrap(), b"two");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_crash_between_the_renames_leaves_the_old_folder_found() {
        let d = scratch("crash");
        write_dir_atomic(&d, "ck", fill("one")).unwrap();
        // What a crash after the first rename leaves: ck.old/ and a
        // complete (or half-written) ck.new/.
        std::fs::rename(d.join("ck"), d.join("ck.old")).unwrap();
        std::fs::create_dir(d.join("ck.new")).unwrap();
        std::fs::write(d.join("ck.new/a"), b"tw").unwrap();
        assert_eq!(find_dir(&d, "ck"), Some(d.join("ck.old")));
        write_dir_atomic(&d, "ck", fill("two")).unwrap();
        assert_eq!(find_dir(&d, "ck"), Some(d.join("ck")));
        assert_eq!(std::fs::read(d.join("ck/b")).unwrap(), b"two");
        assert!(!d.join("ck.old").exists() && !d.join("ck.new").exists());
        assert_eq!(find_dir(&d, "nothing"), None);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
