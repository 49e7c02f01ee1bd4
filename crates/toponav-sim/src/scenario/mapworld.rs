//! Worlds from ROS map_server occupancy grids.
//!
//! Every cell that is not free (occupied, unknown, or in scale mode any value
//! above 0) blocks: unknown space is not traversable. Occupancy maps carry no
//! landmarks, so they come from an optional sidecar `landmarks.toml` in the
//! YAML's directory, or are placed from a seed on wall faces next to free
//! space, preferring corners (like signs on walls: they do not narrow
//! corridors). Density: `scenario.map_landmark_density` per 100 m^2 of free
//! space, at least 4.

use super::appearance::sample_appearance;
use super::{assign_pairs, sample_pairs};
use crate::config::SimConfig;
use crate::error::SimError;
use crate::world::{CellLayer, Landmark, ObjectClass, World};
use rand::{Rng, SeedableRng};
use serde::Deserialize;
use std::path::Path;
use toponav_core::{Pose2, Vec2};
use toponav_rosmap::OccupancyGrid;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Sidecar {
    landmark: Vec<SidecarLandmark>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SidecarLandmark {
    x: f64,
    y: f64,
    #[serde(default = "default_class")]
    class: ObjectClass,
    #[serde(default = "default_radius")]
    radius: f64,
}

fn default_class() -> ObjectClass {
    ObjectClass::Object
}
fn default_radius() -> f64 {
    0.15
}

/// The blocked-cell layer of an occupancy grid.
pub fn cell_layer(grid: &OccupancyGrid) -> CellLayer {
    CellLayer {
        origin: Pose2::new(grid.origin.x, grid.origin.y, grid.origin.yaw),
        resolution: grid.resolution,
        width: grid.width,
        height: grid.height,
        blocked: grid.data.iter().map(|&v| v != 0).collect(),
    }
}

/// Builds a world from `yaml` (a map_server YAML file). `pairs` are explicit
/// start/goal pairs (map frame); when empty, `cfg.scenario.pairs_per_world`
/// pairs are sampled from `seed`.
pub fn load_map_world(
    yaml: &Path,
    cfg: &SimConfig,
    seed: u64,
    pairs: &[(Pose2, Vec2)],
) -> Result<World, SimError> {
    let grid = OccupancyGrid::load(yaml)?;
    let layer = cell_layer(&grid);
    // The arena is the free space's bounding box: unknown space around a
    // mapped area blocks anyway, and the planning/coverage grids stay small.
    let (min, max) = layer.free_bounds();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let sidecar = yaml
        .parent()
        .unwrap_or(Path::new("."))
        .join("landmarks.toml");
    // `exists` follows symlinks: a dangling link would silently mean "no
    // sidecar". Anything at the path (a link included) is read, and a
    // dangling link is an error naming it.
    let landmarks = if std::fs::symlink_metadata(&sidecar).is_ok() {
        read_sidecar(&sidecar, &mut rng)?
    } else {
        place_landmarks(&layer, cfg, &mut rng)
    };
    let name = yaml
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let dir = yaml
        .parent()
        .and_then(|p| p.file_name())
        .map(|s| s.to_string_lossy().into_owned());
    let label = match dir {
        Some(d) if name == "map" => d,
        _ => name,
    };
    let mut world = World::new(
        label,
        min,
        max,
        vec![],
        vec![],
        landmarks,
        None,
        Some(layer),
    );
    if pairs.is_empty() {
        let mut prng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0xA5A5_A5A5);
        let mut c = cfg.clone();
        // Maps are often small: keep start and goal a robot-sized distance apart at least.
        c.scenario.min_goal_distance_frac = c.scenario.min_goal_distance_frac.min(0.25);
        world.pairs = sample_pairs(&world, &c, &mut prng, cfg.scenario.pairs_per_world)?;
    } else {
        world.pairs = assign_pairs(&world, cfg, pairs)?;
    }
    Ok(world)
}

fn read_sidecar<R: Rng>(path: &Path, rng: &mut R) -> Result<Vec<Landmark>, SimError> {
    let err = |message: String| SimError::WorldFile {
        path: path.to_path_buf(),
        message,
    };
    let text =
        toponav_core::fsutil::read_regular_string(path, toponav_core::fsutil::MAX_TEXT_BYTES)
            .map_err(|e| err(format!("cannot read: {e}")))?;
    let s: Sidecar = toponav_core::parse::from_toml(&text).map_err(err)?;
    s.landmark
        .iter()
        .enumerate()
        .map(|(i, l)| {
            if !(l.x.is_finite() && l.y.is_finite() && l.radius.is_finite() && l.radius > 0.0) {
                return Err(err(format!(
                    "landmark[{i}]: x, y must be finite and radius > 0"
                )));
            }
            Ok(Landmark {
                id: i as u32,
                position: Vec2::new(l.x, l.y),
                radius: l.radius,
                appearance: sample_appearance(rng, l.class),
            })
        })
        .collect()
}

fn place_landmarks<R: Rng>(layer: &CellLayer, cfg: &SimConfig, rng: &mut R) -> Vec<Landmark> {
    // Candidates: blocked cells with a free 4-neighbour (wall faces), scored by
    // the number of blocked cells around them (corners score higher).
    let (w, h) = (layer.width as isize, layer.height as isize);
    let mut cands: Vec<(usize, usize, u32)> = Vec::new();
    let mut free_cells = 0usize;
    for row in 0..h {
        for col in 0..w {
            if !layer.is_blocked(col, row) {
                free_cells += 1;
                continue;
            }
            let face = [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|&(dx, dy)| {
                !layer.is_blocked(col + dx, row + dy)
                    && (0..w).contains(&(col + dx))
                    && (0..h).contains(&(row + dy))
            });
            if !face {
                continue;
            }
            let mut score = 0;
            for dy in -2..=2 {
                for dx in -2..=2 {
                    score += layer.is_blocked(col + dx, row + dy) as u32;
                }
            }
            cands.push((col as usize, row as usize, score));
        }
    }
    let free_area = free_cells as f64 * layer.resolution * layer.resolution;
    let n = ((cfg.scenario.map_landmark_density * free_area / 100.0).round() as usize).max(4);
    let mut out: Vec<Landmark> = Vec::new();
    let min_sep = 1.0;
    let mut tries = 0;
    while out.len() < n && !cands.is_empty() && tries < 20 * n + 100 {
        tries += 1;
        // Weighted pick: corners (high scores) more likely.
        let total: u64 = cands.iter().map(|c| (c.2 as u64).pow(2)).sum();
        let mut r = rng.random_range(0..total.max(1));
        let mut k = 0;
        for (i, c) in cands.iter().enumerate() {
            let wgt = (c.2 as u64).pow(2);
            if r < wgt {
                k = i;
                break;
            }
            r -= wgt;
        }
        let (col, row, _) = cands.swap_remove(k);
        let p = layer.cell_center(col, row);
        if out.iter().any(|l| l.position.dist(p) < min_sep) {
            continue;
        }
        let class = if rng.random::<f64>() < 0.7 {
            ObjectClass::Object
        } else {
            ObjectClass::Structure
        };
        out.push(Landmark {
            id: out.len() as u32,
            position: p,
            radius: 0.1,
            appearance: sample_appearance(rng, class),
        });
    }
    out
}
