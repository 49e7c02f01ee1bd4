//! `toponav map info`: size, resolution, origin and cell counts of a ROS map.

use anyhow::Result;
use clap::Subcommand;
use serde_json::json;
use std::path::PathBuf;
use toponav_rosmap::{MapYaml, OccupancyGrid};

/// Map subcommands.
#[derive(Subcommand, Debug)]
pub enum MapCommand {
    /// Print size, resolution, origin and free/occupied/unknown cell counts.
    Info {
        /// The map_server YAML file.
        file: PathBuf,
        /// Print JSON: {"width", "height", "resolution", "origin", "free", "occupied", "unknown"}.
        #[arg(long)]
        json: bool,
    },
}

/// Runs the command.
pub fn run(c: MapCommand) -> Result<()> {
    match c {
        MapCommand::Info { file, json } => {
            let yaml = MapYaml::load(&file)?;
            yaml.deny_unknown_keys(&file)?;
            let g = OccupancyGrid::from_yaml(&yaml, &file)?;
            let (free, occupied, unknown) = g.counts();
            if json {
                let v = json!({
                    "width": g.width, "height": g.height, "resolution": g.resolution,
                    "origin": [g.origin.x, g.origin.y, g.origin.yaw],
                    "free": free, "occupied": occupied, "unknown": unknown,
                });
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                println!("{}", file.display());
                println!(
                    "  size:       {} x {} cells ({:.2} m x {:.2} m)",
                    g.width,
                    g.height,
                    g.width as f64 * g.resolution,
                    g.height as f64 * g.resolution
                );
                println!("  resolution: {} m/cell", g.resolution);
                println!(
                    "  origin:     ({}, {}, {}) (x m, y m, yaw rad)",
                    g.origin.x, g.origin.y, g.origin.yaw
                );
                let n = (g.width * g.height).max(1) as f64;
                println!("  free:       {free} ({:.1} %)", free as f64 / n * 100.0);
                println!(
                    "  occupied:   {occupied} ({:.1} %)",
                    occupied as f64 / n * 100.0
                );
                println!(
                    "  unknown:    {unknown} ({:.1} %)",
                    unknown as f64 / n * 100.0
                );
                let other = g.width * g.height - free - occupied - unknown;
                if other > 0 {
                    println!("  other:      {other} (scale/raw mode values)");
                }
            }
            Ok(())
        }
    }
}
