//! The map_server YAML metadata file ([`MapYaml`]).
//!
//! Keys and defaults follow ROS map_server (`map_server/src/main.cpp`, ROS 1)
//! and nav2_map_server (`loadMapYaml` in `nav2_map_server/src/map_io.cpp`):
//! `image`, `resolution`, `origin`, `occupied_thresh` and `free_thresh` are
//! required; `mode` defaults to `trinary`; unknown keys are ignored. Both ROS
//! loaders also require `negate`; this loader is more lenient there and
//! defaults it to 0 (false). It additionally refuses values
//! map_server would silently accept and misbehave on: a resolution that is
//! not finite and > 0, NaN/infinite origins, thresholds outside [0, 1] or
//! `free_thresh >= occupied_thresh` (nav2's map_saver refuses the same).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::MapError;
use crate::yaml_doc::{parse_entries, parse_f64, Entry, Value};

/// How pixel values become cell values (the YAML's `mode` key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// -1 unknown, 0 free, 100 occupied (map_server's default).
    #[default]
    Trinary,
    /// 0 free, 100 occupied, values in between scaled to 0..=99.
    Scale,
    /// The (possibly negated) 8-bit pixel value itself, stored as `i8`.
    Raw,
}

/// Cap of a map YAML file, bytes (1 MiB: map_server's YAML is a few
/// lines). It is read with [`toponav_core::fsutil::read_regular`], which
/// also refuses what is not a regular file (a device, a FIFO).
pub const MAX_YAML_BYTES: u64 = 1 << 20;

impl Mode {
    /// Parses the YAML spelling (`trinary`, `scale`, `raw`; case-sensitive as in map_server).
    pub fn parse(text: &str) -> Option<Mode> {
        match text {
            "trinary" => Some(Mode::Trinary),
            "scale" => Some(Mode::Scale),
            "raw" => Some(Mode::Raw),
            _ => None,
        }
    }

    /// The YAML spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Trinary => "trinary",
            Mode::Scale => "scale",
            Mode::Raw => "raw",
        }
    }
}

/// The contents of a map_server YAML file, validated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapYaml {
    /// Image file; a relative `image:` is resolved against the YAML file's
    /// directory, as map_server does (`dirname(yaml) + '/' + image`).
    pub image: PathBuf,
    /// Size of one cell (one pixel), metres per cell; finite and > 0.
    pub resolution: f64,
    /// Pose of the lower-left corner of the lower-left pixel in the map frame:
    /// `[x (m), y (m), yaw (rad, counter-clockwise)]`; finite.
    pub origin: [f64; 3],
    /// If true, white pixels are occupied and black ones free (`negate: 1`).
    pub negate: bool,
    /// Occupancy probability above which a cell is occupied; in [0, 1].
    pub occupied_thresh: f64,
    /// Occupancy probability below which a cell is free; in [0, 1], < `occupied_thresh`.
    pub free_thresh: f64,
    /// How pixel values are turned into cell values.
    pub mode: Mode,
    /// Keys that map_server does not read, in file order (ignored, kept for reporting).
    pub unknown_keys: Vec<String>,
}

/// Keys map_server reads.
const KNOWN_KEYS: [&str; 7] = [
    "image",
    "resolution",
    "origin",
    "negate",
    "occupied_thresh",
    "free_thresh",
    "mode",
];

impl MapYaml {
    /// Reads and validates the YAML file at `path`.
    pub fn load(path: impl AsRef<Path>) -> Result<MapYaml, MapError> {
        let path = path.as_ref();
        let bytes = toponav_core::fsutil::read_regular(path, MAX_YAML_BYTES).map_err(|source| {
            MapError::YamlIo {
                path: path.to_path_buf(),
                source,
            }
        })?;
        MapYaml::from_bytes(&bytes, path)
    }

    /// Refuses a file with keys map_server does not read
    /// ([`MapError::UnknownKey`] naming the first): a misspelt key such as
    /// `ocupied_thresh` would otherwise silently give the default. `path`
    /// names the file in the error.
    pub fn deny_unknown_keys(&self, path: &Path) -> Result<(), MapError> {
        match self.unknown_keys.first() {
            Some(k) => Err(MapError::UnknownKey {
                path: path.to_path_buf(),
                key: k.clone(),
            }),
            None => Ok(()),
        }
    }

    /// Parses the YAML file's `bytes` (UTF-8 checked); `path` is the file
    /// they came from (used to resolve a relative `image` and to name the
    /// file in errors).
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<MapYaml, MapError> {
        let text = std::str::from_utf8(bytes).map_err(|e| MapError::Syntax {
            path: path.to_path_buf(),
            line: 1 + bytes[..e.valid_up_to()]
                .iter()
                .filter(|b| **b == b'\n')
                .count(),
            reason: "not valid UTF-8".to_string(),
        })?;
        MapYaml::parse(text, path)
    }

    /// Parses YAML `text`; `path` is the file it came from (used to resolve a
    /// relative `image` and to name the file in errors).
    pub fn parse(text: &str, path: &Path) -> Result<MapYaml, MapError> {
        let entries = parse_entries(text, path)?;
        let get = |key: &'static str| entries.iter().find(|e| e.key == key);
        let need = |key: &'static str| {
            get(key).ok_or(MapError::MissingKey {
                path: path.to_path_buf(),
                key,
            })
        };
        let wrong = |e: &Entry, key: &'static str, expected: &'static str| MapError::WrongType {
            path: path.to_path_buf(),
            line: e.line,
            key,
            expected,
            found: e.value.describe(),
        };
        let number = |key: &'static str| -> Result<f64, MapError> {
            let e = need(key)?;
            match &e.value {
                Value::Scalar(s) => parse_f64(s).ok_or_else(|| wrong(e, key, "a number")),
                _ => Err(wrong(e, key, "a number")),
            }
        };

        let image_entry = need("image")?;
        let image = match &image_entry.value {
            Value::Scalar(s) if !s.is_empty() => resolve_image(path, s),
            _ => return Err(wrong(image_entry, "image", "a non-empty file name")),
        };

        let resolution = number("resolution")?;
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(MapError::Resolution {
                path: path.to_path_buf(),
                value: resolution,
            });
        }

        let origin = parse_origin(need("origin")?, path)?;

        let occupied_thresh = number("occupied_thresh")?;
        let free_thresh = number("free_thresh")?;
        check_thresholds(free_thresh, occupied_thresh, path)?;

        let negate = match get("negate") {
            None => false,
            Some(e) => match &e.value {
                Value::Scalar(s) => match s.as_str() {
                    "0" | "false" | "False" | "FALSE" => false,
                    "1" | "true" | "True" | "TRUE" => true,
                    _ => return Err(wrong(e, "negate", "0, 1, true or false")),
                },
                _ => return Err(wrong(e, "negate", "0, 1, true or false")),
            },
        };

        let mode = match get("mode") {
            None => Mode::Trinary,
            Some(e) => match &e.value {
                Value::Scalar(s) => Mode::parse(s).ok_or_else(|| MapError::UnknownMode {
                    path: path.to_path_buf(),
                    line: e.line,
                    found: s.clone(),
                })?,
                _ => return Err(wrong(e, "mode", "trinary, scale or raw")),
            },
        };

        let unknown_keys = entries
            .iter()
            .filter(|e| !KNOWN_KEYS.contains(&e.key.as_str()))
            .map(|e| e.key.clone())
            .collect();

        Ok(MapYaml {
            image,
            resolution,
            origin,
            negate,
            occupied_thresh,
            free_thresh,
            mode,
            unknown_keys,
        })
    }
}

/// `image` relative to the YAML's directory unless absolute.
fn resolve_image(yaml: &Path, image: &str) -> PathBuf {
    let image = Path::new(image);
    match yaml.parent() {
        Some(dir) if !image.is_absolute() => dir.join(image),
        _ => image.to_path_buf(),
    }
}

/// `origin: [x, y, yaw]`, three finite numbers.
fn parse_origin(e: &Entry, path: &Path) -> Result<[f64; 3], MapError> {
    let items = match &e.value {
        Value::List(items) => items,
        _ => {
            return Err(MapError::WrongType {
                path: path.to_path_buf(),
                line: e.line,
                key: "origin",
                expected: "a list [x, y, yaw]",
                found: e.value.describe(),
            })
        }
    };
    if items.len() != 3 {
        return Err(MapError::Origin {
            path: path.to_path_buf(),
            reason: format!(
                "must have 3 elements [x, y, yaw], found {} (line {})",
                items.len(),
                e.line
            ),
        });
    }
    let mut origin = [0.0; 3];
    for (slot, (item, name)) in origin.iter_mut().zip(items.iter().zip(["x", "y", "yaw"])) {
        let v = parse_f64(item).ok_or_else(|| MapError::WrongType {
            path: path.to_path_buf(),
            line: e.line,
            key: "origin",
            expected: "three numbers [x, y, yaw]",
            found: e.value.describe(),
        })?;
        if !v.is_finite() {
            return Err(MapError::Origin {
                path: path.to_path_buf(),
                reason: format!("{name} must be finite, found {v} (line {})", e.line),
            });
        }
        *slot = v;
    }
    Ok(origin)
}

/// Both thresholds in [0, 1] and `free < occupied`.
fn check_thresholds(free: f64, occupied: f64, path: &Path) -> Result<(), MapError> {
    let in_unit = |v: f64| (0.0..=1.0).contains(&v);
    let reason = if !in_unit(occupied) {
        "occupied_thresh must be in [0, 1]"
    } else if !in_unit(free) {
        "free_thresh must be in [0, 1]"
    } else if free >= occupied {
        "free_thresh must be smaller than occupied_thresh"
    } else {
        return Ok(());
    };
    Err(MapError::Thresholds {
        path: path.to_path_buf(),
        free,
        occupied,
        reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "image: map.pgm\nresolution: 0.05\norigin: [-10, -10, 0]\n\
                        occupied_thresh: 0.65\nfree_thresh: 0.196\n";

    fn parse(text: &str) -> Result<MapYaml, MapError> {
        MapYaml::parse(text, Path::new("maps/m.yaml"))
    }

    #[test]
    fn defaults_and_resolution_of_image() {
        let y = parse(GOOD).unwrap();
        assert_eq!(y.image, Path::new("maps/map.pgm"));
        assert!(!y.negate);
        assert_eq!(y.mode, Mode::Trinary);
        assert_eq!(y.origin, [-10.0, -10.0, 0.0]);
        let abs = parse(&GOOD.replace("map.pgm", "/abs/map.pgm")).unwrap();
        assert_eq!(abs.image, Path::new("/abs/map.pgm"));
    }

    #[test]
    fn negate_spellings_mode_and_unknown_keys() {
        for (v, want) in [("0", false), ("1", true), ("true", true), ("False", false)] {
            let y = parse(&format!("{GOOD}negate: {v}\n")).unwrap();
            assert_eq!(y.negate, want, "{v}");
        }
        let y = parse(&format!("{GOOD}mode: scale\ntrinary: true\nfoo: bar\n")).unwrap();
        assert_eq!(y.mode, Mode::Scale);
        assert_eq!(y.unknown_keys, vec!["trinary", "foo"]);
        let e = y.deny_unknown_keys(Path::new("maps/m.yaml")).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("maps/m.yaml: unknown key `trinary`"),
            "{e}"
        );
        assert!(parse(GOOD)
            .unwrap()
            .deny_unknown_keys(Path::new("m.yaml"))
            .is_ok());
        assert!(matches!(
            parse(&format!("{GOOD}negate: 2\n")),
            Err(MapError::WrongType { key: "negate", .. })
        ));
        assert!(matches!(
            parse(&format!("{GOOD}mode: Trinary\n")),
            Err(MapError::UnknownMode { .. })
        ));
    }

    #[test]
    fn a_flow_style_document_is_the_same_map() {
        // Valid YAML, and what map_server (yaml-cpp) reads: one flow mapping.
        let flow = "{image: map.pgm, resolution: 0.05, origin: [-10, -10, 0], \
                    occupied_thresh: 0.65, free_thresh: 0.196}";
        assert_eq!(parse(flow).unwrap(), parse(GOOD).unwrap());
    }

    #[test]
    fn refuses_bad_values() {
        let cases: [(&str, &str); 6] = [
            ("resolution: 0.05", "resolution: -0.05"),
            ("resolution: 0.05", "resolution: .nan"),
            ("[-10, -10, 0]", "[-10, -10]"),
            ("[-10, -10, 0]", "[.inf, -10, 0]"),
            ("free_thresh: 0.196", "free_thresh: 0.65"),
            ("occupied_thresh: 0.65", "occupied_thresh: 1.5"),
        ];
        for (from, to) in cases {
            let err = parse(&GOOD.replace(from, to)).unwrap_err();
            assert!(err.to_string().starts_with("maps/m.yaml"), "{err}");
            assert!(
                matches!(
                    err,
                    MapError::Resolution { .. }
                        | MapError::Origin { .. }
                        | MapError::Thresholds { .. }
                ),
                "{to}: {err}"
            );
        }
        assert!(matches!(
            parse(&GOOD.replace("resolution: 0.05\n", "")),
            Err(MapError::MissingKey {
                key: "resolution",
                ..
            })
        ));
        assert!(matches!(
            parse(&GOOD.replace("0.05", "[0.05]")),
            Err(MapError::WrongType {
                key: "resolution",
                ..
            })
        ));
        assert!(matches!(
            parse(&GOOD.replace("map.pgm", "''")),
            Err(MapError::WrongType { key: "image", .. })
        ));
    }
}
