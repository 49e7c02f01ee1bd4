//! The ROS map loader (map_server YAML + PGM) on arbitrary bytes.
//!
//! Input: the YAML file's bytes, one NUL byte, the PGM file's bytes (no
//! NUL: the YAML alone, with an empty image). Any input must give a map or
//! a `MapError` naming a file, never a panic, and a map must be consistent.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use toponav_rosmap::OccupancyGrid;

fuzz_target!(|data: &[u8]| {
    let (yaml, pgm) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let yaml_path = Path::new("fuzz/map.yaml");
    match OccupancyGrid::from_bytes(yaml, pgm, yaml_path) {
        Ok(m) => {
            assert_eq!(m.data.len(), m.width * m.height);
            assert!(m.resolution.is_finite() && m.resolution > 0.0);
            let (f, o, u) = m.counts();
            assert!(f + o + u <= m.data.len());
            let _ = m.world_to_cell(m.origin.x, m.origin.y);
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(!msg.is_empty());
            assert!(!e.path().as_os_str().is_empty(), "{msg}");
        }
    }
});
