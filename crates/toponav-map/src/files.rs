//! File helpers: atomic writes and size-bounded reads.

use crate::error::TopoMapError;
use std::fs::File;
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};

/// Largest map file [`TopoMap::load`](crate::TopoMap::load) reads, bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

fn io_err(path: &Path, source: std::io::Error) -> TopoMapError {
    TopoMapError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same
/// directory is written and fsynced, renamed over `path`, and the directory
/// is fsynced so the rename itself survives a crash. Readers see the old
/// file or the new one, never a mix.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), TopoMapError> {
    let name = path.file_name().ok_or_else(|| {
        io_err(
            path,
            std::io::Error::new(ErrorKind::InvalidInput, "path has no file name"),
        )
    })?;
    let dir: PathBuf = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        let mut f = File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
        f.write_all(bytes).map_err(|e| io_err(&tmp, e))?;
        f.sync_all().map_err(|e| io_err(&tmp, e))?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
        return result;
    }
    sync_dir(&dir)
}

/// Fsyncs a directory; file systems that cannot (EINVAL, unsupported) are
/// not an error.
fn sync_dir(dir: &Path) -> Result<(), TopoMapError> {
    match File::open(dir).and_then(|d| d.sync_all()) {
        Ok(()) => Ok(()),
        Err(e) if matches!(e.kind(), ErrorKind::InvalidInput | ErrorKind::Unsupported) => Ok(()),
        Err(e) => Err(io_err(dir, e)),
    }
}

/// Reads a UTF-8 file of at most `MAX_FILE_BYTES` that is a regular file
/// (after symlinks: a FIFO would block at open, a device be read for ever).
pub(crate) fn read_bounded(path: &Path) -> Result<String, TopoMapError> {
    let bytes = toponav_core::fsutil::read_regular(path, MAX_FILE_BYTES).map_err(|e| {
        if e.kind() == ErrorKind::InvalidInput {
            TopoMapError::invalid(&path.display().to_string(), "<file>", e.to_string())
        } else {
            io_err(path, e)
        }
    })?;
    String::from_utf8(bytes).map_err(|e| TopoMapError::Parse {
        file: path.display().to_string(),
        message: format!("not UTF-8: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp_dir(tag: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("toponav-map-files-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let d = tmp_dir("atomic");
        let p = d.join("a.json");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(read_bounded(&p).unwrap(), "two");
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn missing_dir_and_non_utf8_are_errors_naming_the_file() {
        let d = tmp_dir("errs");
        let e = write_atomic(&d.join("nope/a.json"), b"x").unwrap_err();
        assert!(e.to_string().contains("nope"), "{e}");
        let p = d.join("bin.json");
        std::fs::write(&p, [0xff, 0xfe]).unwrap();
        let e = read_bounded(&p).unwrap_err().to_string();
        assert!(e.contains("bin.json") && e.contains("UTF-8"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
