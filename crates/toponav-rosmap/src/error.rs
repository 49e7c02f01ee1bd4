//! The one error type of this crate.
//!
//! Every variant carries the path of the file it is about, and every message
//! starts with that path, so a command-line tool can print the error as it is
//! and exit with status 2 ("bad input, the message names the file/field").

use std::path::PathBuf;

/// Everything that can go wrong while loading a map_server map.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MapError {
    /// The YAML file could not be read (missing, a directory, no permission...).
    #[error("{}: cannot read map YAML: {source}", path.display())]
    YamlIo {
        /// The YAML file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },

    /// The image file named by the YAML's `image` key does not exist.
    #[error(
        "{}: image file not found (named by `image` in {})",
        image.display(),
        yaml.display()
    )]
    ImageNotFound {
        /// The image path, resolved relative to the YAML's directory.
        image: PathBuf,
        /// The YAML file that names it.
        yaml: PathBuf,
    },

    /// The image file exists but could not be read.
    #[error("{}: cannot read image: {source}", path.display())]
    ImageIo {
        /// The image file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },

    /// The YAML file is not YAML, or not a mapping of `key: value` entries.
    #[error("{}:{line}: bad YAML: {reason}", path.display())]
    Syntax {
        /// The YAML file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong with the line.
        reason: String,
    },

    /// A key map_server does not read (refused by [`crate::MapYaml::deny_unknown_keys`],
    /// which strict callers such as the `toponav` binary use).
    #[error(
        "{}: unknown key `{key}` (expected only image, resolution, origin, negate, occupied_thresh, free_thresh, mode)",
        path.display()
    )]
    UnknownKey {
        /// The YAML file.
        path: PathBuf,
        /// The first unknown key, as written.
        key: String,
    },

    /// The same key appears twice.
    #[error("{}:{line}: duplicate key `{key}`", path.display())]
    DuplicateKey {
        /// The YAML file.
        path: PathBuf,
        /// 1-based line number of the second occurrence.
        line: usize,
        /// The repeated key.
        key: String,
    },

    /// A key map_server requires is absent.
    #[error("{}: missing required key `{key}`", path.display())]
    MissingKey {
        /// The YAML file.
        path: PathBuf,
        /// The absent key.
        key: &'static str,
    },

    /// A key has a value of the wrong type (a list where a number belongs, ...).
    #[error("{}:{line}: key `{key}`: expected {expected}, found `{found}`", path.display())]
    WrongType {
        /// The YAML file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// The key.
        key: &'static str,
        /// What the key should hold.
        expected: &'static str,
        /// The value as written.
        found: String,
    },

    /// `mode` is not one of `trinary`, `scale`, `raw`.
    #[error(
        "{}:{line}: unknown mode `{found}` (expected trinary, scale or raw)",
        path.display()
    )]
    UnknownMode {
        /// The YAML file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// The value as written.
        found: String,
    },

    /// `resolution` is not a finite number > 0.
    #[error(
        "{}: resolution must be a finite number > 0 (metres per cell), found {value}",
        path.display()
    )]
    Resolution {
        /// The YAML file.
        path: PathBuf,
        /// The value read.
        value: f64,
    },

    /// `origin` does not have 3 elements or holds NaN/infinity.
    #[error("{}: origin {reason}", path.display())]
    Origin {
        /// The YAML file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },

    /// A threshold is outside [0, 1], not finite, or `free_thresh >= occupied_thresh`.
    #[error(
        "{}: bad thresholds (free_thresh {free}, occupied_thresh {occupied}): {reason}",
        path.display()
    )]
    Thresholds {
        /// The YAML file.
        path: PathBuf,
        /// `free_thresh` as read.
        free: f64,
        /// `occupied_thresh` as read.
        occupied: f64,
        /// Which rule is broken.
        reason: &'static str,
    },

    /// The image does not start with a PGM magic number.
    #[error("{}: not a PGM image: expected P5 or P2, found \"{found}\"", path.display())]
    BadMagic {
        /// The image file.
        path: PathBuf,
        /// The first bytes of the file, escaped.
        found: String,
    },

    /// The PGM header (width, height, maxval) cannot be parsed.
    #[error("{}: bad PGM header: {reason}", path.display())]
    BadHeader {
        /// The image file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },

    /// The PGM maxval is 0 or above 65535.
    #[error("{}: bad PGM maxval {maxval} (must be 1..=65535)", path.display())]
    BadMaxval {
        /// The image file.
        path: PathBuf,
        /// The maxval as read.
        maxval: u64,
    },

    /// Width or height is 0, or width * height is above [`crate::MAX_CELLS`].
    #[error(
        "{}: refusing PGM dimensions {width} x {height} (each side must be >= 1 and \
         width * height <= {max} cells)",
        path.display(),
        max = crate::MAX_CELLS
    )]
    Dimensions {
        /// The image file.
        path: PathBuf,
        /// Width in pixels as read.
        width: u64,
        /// Height in pixels as read.
        height: u64,
    },

    /// Fewer pixel bytes (P5) or values (P2) than width * height.
    #[error(
        "{}: truncated pixel data: expected {expected} {unit}, found {found}",
        path.display()
    )]
    Truncated {
        /// The image file.
        path: PathBuf,
        /// How many were needed.
        expected: usize,
        /// How many are present.
        found: usize,
        /// `"bytes"` (P5) or `"pixel values"` (P2).
        unit: &'static str,
    },

    /// A pixel value is above the header's maxval.
    #[error(
        "{}: pixel {index} (row-major from the top-left) has value {value}, above maxval {maxval}",
        path.display()
    )]
    PixelOutOfRange {
        /// The image file.
        path: PathBuf,
        /// Index of the pixel, row-major from the top-left of the image.
        index: usize,
        /// The value read.
        value: u64,
        /// The header's maxval.
        maxval: u16,
    },

    /// ASCII (P2) pixel data holds something that is not a decimal number.
    #[error("{}: bad ASCII pixel data at byte {offset}: {reason}", path.display())]
    BadPixelData {
        /// The image file.
        path: PathBuf,
        /// Byte offset in the file.
        offset: usize,
        /// What is wrong.
        reason: String,
    },
}

impl MapError {
    /// The file the error is about (the YAML or the image).
    pub fn path(&self) -> &std::path::Path {
        match self {
            MapError::YamlIo { path, .. }
            | MapError::ImageIo { path, .. }
            | MapError::Syntax { path, .. }
            | MapError::DuplicateKey { path, .. }
            | MapError::UnknownKey { path, .. }
            | MapError::MissingKey { path, .. }
            | MapError::WrongType { path, .. }
            | MapError::UnknownMode { path, .. }
            | MapError::Resolution { path, .. }
            | MapError::Origin { path, .. }
            | MapError::Thresholds { path, .. }
            | MapError::BadMagic { path, .. }
            | MapError::BadHeader { path, .. }
            | MapError::BadMaxval { path, .. }
            | MapError::Dimensions { path, .. }
            | MapError::Truncated { path, .. }
            | MapError::PixelOutOfRange { path, .. }
            | MapError::BadPixelData { path, .. } => path,
            MapError::ImageNotFound { image, .. } => image,
        }
    }
}
