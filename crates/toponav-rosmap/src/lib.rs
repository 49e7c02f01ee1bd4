//! Loader for ROS map_server maps: a YAML metadata file plus a PGM image,
//! classified into an occupancy grid exactly as ROS map_server does.
//!
//! - [`MapYaml`]: the YAML keys (read with a YAML parser, `serde_norway`:
//!   `image`, `resolution`, `origin`, `negate`,
//!   `occupied_thresh`, `free_thresh`, `mode`), validated.
//! - [`PgmImage`]: a `P5` (binary) or `P2` (ASCII) greyscale image, 8 or 16 bit.
//! - [`OccupancyGrid`]: the cells in the nav_msgs/OccupancyGrid convention
//!   (row 0 at the bottom of the image; -1 unknown, 0 free, 100 occupied).
//! - [`MapError`]: every failure, each message naming the file and the field.
//!
//! # Classification (as ROS 1 map_server's `loadMapFromFile`)
//!
//! For a grey pixel `p` (8-bit; samples with maxval < 255 are first stretched
//! to `p * 255 / maxval` as SDL_image does), `occ = (255 - p) / 255`, or
//! `p / 255` with `negate`. Then:
//!
//! - `occ > occupied_thresh` gives 100 and `occ < free_thresh` gives 0; a
//!   tie with either threshold is neither;
//! - otherwise trinary mode gives -1, and scale mode gives `trunc(99 *
//!   ratio)` where `ratio = (occ - free_thresh) / (occupied_thresh -
//!   free_thresh)`, a value in 0..=99;
//! - raw mode stores the (negated) byte as `i8`, so 255 reads as -1.
//!
//! 16-bit images (maxval > 255) use `occ = (maxval - p) / maxval` (nav2's
//! normalisation). See [`MapYaml::classify`] for the source and the
//! differences from nav2_map_server.
//!
//! ```
//! use toponav_rosmap::OccupancyGrid;
//! let yaml = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/turtlebot3_world/map.yaml");
//! let map = OccupancyGrid::load(yaml)?;
//! assert_eq!((map.width, map.height, map.resolution), (384, 384, 0.05));
//! let (free, occupied, unknown) = map.counts();
//! assert_eq!(free + occupied + unknown, 384 * 384);
//! // The map frame's (0, 0) lies in the middle of the map (origin is (-10, -10)).
//! let (col, row) = map.world_to_cell(0.0, 0.0).unwrap();
//! assert_eq!((col, row), (200, 200));
//! # Ok::<(), toponav_rosmap::MapError>(())
//! ```
#![warn(missing_docs)]

mod classify;
mod error;
mod grid;
mod pgm;
mod yaml;
mod yaml_doc;

pub use classify::{FREE, OCCUPIED, UNKNOWN};
pub use error::MapError;
pub use grid::{MapOrigin, OccupancyGrid};
pub use pgm::PgmImage;
pub use yaml::{MapYaml, Mode};

/// The most cells (`width * height`) an image may declare: 2^28 (a
/// 16384 x 16384 map). Larger headers are refused before anything is allocated.
pub const MAX_CELLS: usize = 1 << 28;
