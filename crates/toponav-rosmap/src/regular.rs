//! Reading a map's files safely: only regular files (after following
//! symlinks), and no more bytes than a cap, so that a device (`/dev/zero`)
//! or a FIFO given as the YAML or the image is refused at once instead of
//! being read for ever or blocking.

use std::io::{Error, ErrorKind, Read};
use std::path::Path;

/// Cap of a map YAML file, bytes (1 MiB: map_server's YAML is a few lines).
pub const MAX_YAML_BYTES: u64 = 1 << 20;
/// Cap of a map image, bytes (512 MiB: a 20 000 x 20 000 PGM at 8 bits).
pub const MAX_IMAGE_BYTES: u64 = 512 << 20;

/// The whole file at `path`, if it is a regular file of at most `max` bytes.
pub(crate) fn read_capped(path: &Path, max: u64) -> std::io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            "not a regular file (a folder, device, FIFO or socket)",
        ));
    }
    let over = |n: u64| {
        Error::new(
            ErrorKind::InvalidInput,
            format!("{n} bytes or more, over the cap of {max} bytes"),
        )
    };
    if meta.len() > max {
        return Err(over(meta.len()));
    }
    let mut out = Vec::new();
    std::fs::File::open(path)?
        .take(max + 1)
        .read_to_end(&mut out)?;
    if out.len() as u64 > max {
        return Err(over(out.len() as u64));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_device_is_refused_and_a_small_file_read() {
        let e = read_capped(Path::new("/dev/zero"), 10).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        let p = std::env::temp_dir().join(format!("rosmap-cap-{}", std::process::id()));
        std::fs::write(&p, b"abc").unwrap();
        assert_eq!(read_capped(&p, 3).unwrap(), b"abc");
        assert!(read_capped(&p, 2)
            .unwrap_err()
            .to_string()
            .contains("cap of 2"));
        std::fs::remove_file(&p).unwrap();
    }
}
