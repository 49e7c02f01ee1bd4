//! The loaded map ([`OccupancyGrid`]) in the nav_msgs/OccupancyGrid convention.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::classify::{FREE, OCCUPIED, UNKNOWN};
use crate::error::MapError;
use crate::pgm::{PgmImage, Samples};
use crate::yaml::MapYaml;

/// A 2-D pose in the map frame (nav_msgs/MapMetaData `origin`, flattened).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MapOrigin {
    /// metres, map frame.
    pub x: f64,
    /// metres, map frame.
    pub y: f64,
    /// radians, counter-clockwise from the map frame's x axis.
    pub yaw: f64,
}

/// An occupancy grid as map_server publishes it.
///
/// Cell `(col, row)` is `data[row * width + col]`; row 0 is the BOTTOM row of
/// the image (map_server flips the image vertically) and column 0 its left
/// column. Cell `(0, 0)`'s lower-left corner sits at `origin`; the grid's x
/// axis (increasing `col`) points along `origin.yaw`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// Number of columns, cells (= image width in pixels).
    pub width: usize,
    /// Number of rows, cells (= image height in pixels).
    pub height: usize,
    /// Cell side, metres per cell.
    pub resolution: f64,
    /// Pose of the lower-left corner of cell (0, 0), map frame.
    pub origin: MapOrigin,
    /// Cell values, row-major from the bottom-left cell: -1 unknown, 0 free,
    /// 100 occupied (trinary); 0..=99 in between (scale); the 8-bit pixel
    /// value reinterpreted as `i8` (raw).
    pub data: Vec<i8>,
}

impl OccupancyGrid {
    /// Cell value of an unknown cell.
    pub const UNKNOWN: i8 = UNKNOWN;
    /// Cell value of a free cell.
    pub const FREE: i8 = FREE;
    /// Cell value of an occupied cell.
    pub const OCCUPIED: i8 = OCCUPIED;

    /// Loads the map described by the map_server YAML file at `yaml_path`.
    pub fn load(yaml_path: impl AsRef<Path>) -> Result<OccupancyGrid, MapError> {
        let yaml_path = yaml_path.as_ref();
        let yaml = MapYaml::load(yaml_path)?;
        OccupancyGrid::from_yaml(&yaml, yaml_path)
    }

    /// Builds the map from the bytes of its YAML file and of its PGM image,
    /// without touching the file system (`yaml_path` only names the YAML
    /// file in errors; the image is named by the YAML's `image` key). The
    /// same checks as [`OccupancyGrid::load`]; the fuzz target's entry point.
    pub fn from_bytes(
        yaml: &[u8],
        pgm: &[u8],
        yaml_path: &Path,
    ) -> Result<OccupancyGrid, MapError> {
        let yaml = MapYaml::from_bytes(yaml, yaml_path)?;
        let image = PgmImage::decode(pgm, &yaml.image)?;
        Ok(OccupancyGrid::from_image(&yaml, &image))
    }

    /// Reads `yaml.image` and classifies it; `yaml_path` names the YAML file
    /// in the error when the image is missing.
    pub fn from_yaml(yaml: &MapYaml, yaml_path: &Path) -> Result<OccupancyGrid, MapError> {
        let image = PgmImage::load(&yaml.image).map_err(|e| match e {
            MapError::ImageIo { path, source } if source.kind() == std::io::ErrorKind::NotFound => {
                MapError::ImageNotFound {
                    image: path,
                    yaml: yaml_path.to_path_buf(),
                }
            }
            other => other,
        })?;
        Ok(OccupancyGrid::from_image(yaml, &image))
    }

    /// Classifies `image` under `yaml`'s thresholds, negate and mode, flipping
    /// it so that the image's top row becomes the grid's last row.
    pub fn from_image(yaml: &MapYaml, image: &PgmImage) -> OccupancyGrid {
        let (width, height) = (image.width(), image.height());
        let mut data = vec![UNKNOWN; width * height];
        let table = yaml.lookup_table(image.maxval());
        let lookup = |s: usize| table.get(s).copied().unwrap_or(UNKNOWN);
        if width > 0 {
            let rows = data.chunks_exact_mut(width).rev();
            match image.samples() {
                Samples::Eight(px) => {
                    for (dst, src) in rows.zip(px.chunks_exact(width)) {
                        for (d, &s) in dst.iter_mut().zip(src) {
                            *d = lookup(usize::from(s));
                        }
                    }
                }
                Samples::Sixteen(px) => {
                    for (dst, src) in rows.zip(px.chunks_exact(width)) {
                        for (d, &s) in dst.iter_mut().zip(src) {
                            *d = lookup(usize::from(s));
                        }
                    }
                }
            }
        }
        OccupancyGrid {
            width,
            height,
            resolution: yaml.resolution,
            origin: MapOrigin {
                x: yaml.origin[0],
                y: yaml.origin[1],
                yaw: yaml.origin[2],
            },
            data,
        }
    }

    /// `(free, occupied, unknown)` cell counts: cells equal to 0, to 100 and
    /// to -1. Scale-mode values 1..=99 and other raw values are in none of
    /// the three, so the sum equals `width * height` only in trinary mode.
    pub fn counts(&self) -> (usize, usize, usize) {
        let mut hist = [0usize; 256];
        for &v in &self.data {
            hist[v as u8 as usize] += 1;
        }
        (
            hist[FREE as u8 as usize],
            hist[OCCUPIED as u8 as usize],
            hist[UNKNOWN as u8 as usize],
        )
    }

    /// Index into `data` of cell `(col, row)`, or `None` outside the grid.
    pub fn index(&self, col: usize, row: usize) -> Option<usize> {
        (col < self.width && row < self.height).then(|| row * self.width + col)
    }

    /// Value of cell `(col, row)` (row 0 at the bottom), or `None` outside the grid.
    pub fn at(&self, col: usize, row: usize) -> Option<i8> {
        self.index(col, row).and_then(|i| self.data.get(i).copied())
    }

    /// True if cell `(col, row)` exists and is free (value 0).
    pub fn is_free(&self, col: usize, row: usize) -> bool {
        self.at(col, row) == Some(FREE)
    }

    /// Centre of cell `(col, row)` in the map frame, metres (origin yaw applied).
    pub fn cell_to_world(&self, col: usize, row: usize) -> (f64, f64) {
        let gx = (col as f64 + 0.5) * self.resolution;
        let gy = (row as f64 + 0.5) * self.resolution;
        let (sin, cos) = self.origin.yaw.sin_cos();
        (
            self.origin.x + cos * gx - sin * gy,
            self.origin.y + sin * gx + cos * gy,
        )
    }

    /// The cell containing map-frame point `(x, y)` (metres), or `None` if it
    /// lies outside the grid (or is NaN). Points on a cell's lower/left edge
    /// belong to that cell.
    pub fn world_to_cell(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let (dx, dy) = (x - self.origin.x, y - self.origin.y);
        let (sin, cos) = self.origin.yaw.sin_cos();
        let col = ((cos * dx + sin * dy) / self.resolution).floor();
        let row = ((-sin * dx + cos * dy) / self.resolution).floor();
        let inside = |v: f64, n: usize| v >= 0.0 && v < n as f64;
        (inside(col, self.width) && inside(row, self.height))
            .then_some((col as usize, row as usize))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(yaw: f64) -> OccupancyGrid {
        OccupancyGrid {
            width: 4,
            height: 3,
            resolution: 0.5,
            origin: MapOrigin {
                x: 1.0,
                y: 2.0,
                yaw,
            },
            data: vec![0, 100, -1, 50, 0, 0, 0, 0, -1, -1, 100, 7],
        }
    }

    #[test]
    fn counts_and_access() {
        let g = grid(0.0);
        assert_eq!(g.counts(), (5, 2, 3));
        assert_eq!(g.at(1, 0), Some(100));
        assert_eq!(g.at(3, 2), Some(7));
        assert_eq!(g.at(4, 0), None);
        assert!(g.is_free(0, 1));
        assert!(!g.is_free(2, 0));
        assert!(!g.is_free(0, 3));
    }

    #[test]
    fn world_round_trip_with_yaw() {
        for yaw in [0.0, 0.3, std::f64::consts::FRAC_PI_2, -2.0] {
            let g = grid(yaw);
            for row in 0..3 {
                for col in 0..4 {
                    let (x, y) = g.cell_to_world(col, row);
                    assert_eq!(g.world_to_cell(x, y), Some((col, row)), "yaw {yaw}");
                }
            }
        }
        let g = grid(std::f64::consts::FRAC_PI_2);
        let (x, y) = g.cell_to_world(0, 0);
        assert!((x - 0.75).abs() < 1e-12 && (y - 2.25).abs() < 1e-12);
        assert_eq!(g.world_to_cell(f64::NAN, 0.0), None);
        assert_eq!(grid(0.0).world_to_cell(0.99, 2.0), None);
        assert_eq!(grid(0.0).world_to_cell(1.0, 2.0), Some((0, 0)));
    }

    #[test]
    fn from_bytes_equals_load_and_names_the_files() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/turtlebot3_world");
        let yaml_path = dir.join("map.yaml");
        let yaml = std::fs::read(&yaml_path).unwrap();
        let pgm = std::fs::read(dir.join("map.pgm")).unwrap();
        let a = OccupancyGrid::from_bytes(&yaml, &pgm, &yaml_path).unwrap();
        assert_eq!(a, OccupancyGrid::load(&yaml_path).unwrap());
        let e = OccupancyGrid::from_bytes(&yaml, &pgm[..pgm.len() / 2], &yaml_path).unwrap_err();
        assert!(e.to_string().contains("map.pgm"), "{e}");
        let e = OccupancyGrid::from_bytes(b"\xff: 1", &pgm, &yaml_path).unwrap_err();
        assert!(e.to_string().contains("map.yaml"), "{e}");
    }
}
