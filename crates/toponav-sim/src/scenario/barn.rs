//! The BARN dataset (Perille et al., "Benchmarking Metric Ground
//! Navigation", SSRR 2020) as a world source, with the protocol of the ICRA
//! BARN Navigation Challenge.
//!
//! The 300 worlds ship in `assets/barn/` (MIT licence, see its
//! `SOURCE.md`) and are compiled into the binary, so `--benchmark barn`
//! needs no file beside it. Each world is a field of cylinders of radius
//! 0.075 m on a 0.15 m lattice inside a U of cylinder walls, open at the
//! far end; the robot starts below the field and the goal is 10 m ahead,
//! beyond it.
//!
//! Frames: the dataset's coordinates are Gazebo's world frame, where the
//! start is (-2, 3). Our arenas start at (0, 0), so a BARN world is that
//! frame shifted by [`BARN_OFFSET`]: the start is (4, 4) and the goal
//! (4, 14). Agents see the goal in their odometry frame, which begins at
//! the start pose, so the shift changes nothing they see.

use super::assign_pairs;
use crate::config::SimConfig;
use crate::error::SimError;
use crate::world::{Circle, World};
use serde::Deserialize;
use std::sync::OnceLock;
use toponav_core::{Pose2, Vec2};

/// Worlds in the dataset.
pub const BARN_WORLDS: usize = 300;
/// Gazebo world frame -> ours, metres.
pub const BARN_OFFSET: Vec2 = Vec2::new(6.0, 1.0);
/// The challenge's start, Gazebo frame: (-2, 3), facing +y.
pub const BARN_START_GAZEBO: Pose2 = Pose2::new(-2.0, 3.0, std::f64::consts::FRAC_PI_2);
/// The challenge's goal, Gazebo frame: 10 m ahead of the start.
pub const BARN_GOAL_GAZEBO: Vec2 = Vec2::new(-2.0, 13.0);
/// Arena of a BARN world in our frame, metres: the field (x 1.5-6, y 1-10.6
/// in our frame), the start and the goal with room around them.
pub const BARN_ARENA: Vec2 = Vec2::new(8.0, 16.0);
/// Speed that defines the optimal time `OT` of a world, m/s (the
/// challenge's `report_test.py`).
pub const BARN_OT_SPEED: f64 = 2.0;
/// Cell size of the dataset's lattice and reference paths, metres.
pub const BARN_CELL_M: f64 = 0.15;

/// The dataset: cylinder centres and reference paths of every world.
#[derive(Debug)]
pub struct BarnDataset {
    /// Radius of every cylinder, metres.
    pub cylinder_radius_m: f64,
    /// Cylinder centres per world, Gazebo frame, metres.
    worlds: Vec<Vec<[f64; 2]>>,
    /// Reference path per world, grid cells (x, y) of the dataset.
    paths: Vec<Vec<[f64; 2]>>,
}

#[derive(Deserialize)]
struct WorldsFile {
    cylinder_radius_m: f64,
    worlds: std::collections::BTreeMap<String, Vec<[f64; 2]>>,
}

#[derive(Deserialize)]
struct PathsFile {
    paths: std::collections::BTreeMap<String, Vec<[f64; 2]>>,
}

fn by_index(
    what: &str,
    m: std::collections::BTreeMap<String, Vec<[f64; 2]>>,
) -> Result<Vec<Vec<[f64; 2]>>, String> {
    let mut out = vec![Vec::new(); BARN_WORLDS];
    let mut seen = vec![false; BARN_WORLDS];
    for (k, v) in m {
        let i: usize = k
            .parse()
            .map_err(|_| format!("{what}: key `{k}` is not a world index"))?;
        if i >= BARN_WORLDS {
            return Err(format!(
                "{what}: world {i} is past the last ({BARN_WORLDS} worlds)"
            ));
        }
        if v.iter().flatten().any(|x| !x.is_finite()) {
            return Err(format!(
                "{what}: world {i} has a coordinate that is not finite"
            ));
        }
        out[i] = v;
        seen[i] = true;
    }
    match seen.iter().position(|s| !s) {
        Some(i) => Err(format!("{what}: world {i} is missing")),
        None => Ok(out),
    }
}

impl BarnDataset {
    /// Parses the dataset's two JSON files (`worlds.json`, `paths.json`).
    pub fn parse(worlds_json: &str, paths_json: &str) -> Result<Self, String> {
        let w: WorldsFile =
            serde_json::from_str(worlds_json).map_err(|e| format!("worlds.json: {e}"))?;
        let p: PathsFile =
            serde_json::from_str(paths_json).map_err(|e| format!("paths.json: {e}"))?;
        if !(w.cylinder_radius_m.is_finite() && w.cylinder_radius_m > 0.0) {
            return Err("worlds.json: cylinder_radius_m must be > 0".into());
        }
        Ok(Self {
            cylinder_radius_m: w.cylinder_radius_m,
            worlds: by_index("worlds.json", w.worlds)?,
            paths: by_index("paths.json", p.paths)?,
        })
    }

    /// The dataset compiled into this build (`assets/barn/`).
    pub fn embedded() -> &'static BarnDataset {
        static DATA: OnceLock<BarnDataset> = OnceLock::new();
        DATA.get_or_init(|| {
            BarnDataset::parse(
                include_str!("../../../../assets/barn/worlds.json"),
                include_str!("../../../../assets/barn/paths.json"),
            )
            .expect("assets/barn: the shipped dataset parses (tested)")
        })
    }

    /// The world index checked against the dataset's size.
    pub fn check_index(index: usize) -> Result<(), SimError> {
        if index < BARN_WORLDS {
            Ok(())
        } else {
            Err(SimError::Config {
                field: "barn world index".into(),
                message: format!("must be in 0..={}, got {index}", BARN_WORLDS - 1),
            })
        }
    }

    /// Cylinder centres of world `index`, our frame, metres.
    pub fn cylinders(&self, index: usize) -> Vec<Vec2> {
        self.worlds[index]
            .iter()
            .map(|c| Vec2::new(c[0], c[1]) + BARN_OFFSET)
            .collect()
    }

    /// The reference path of world `index` in our frame: the start, the
    /// dataset's path cells, the goal (metres).
    pub fn reference_path(&self, index: usize) -> Vec<Vec2> {
        // report_test.py: cell (x, y) -> (x * 0.15 - 4.575, y * 0.15 + 5.075).
        let cell = |c: &[f64; 2]| {
            Vec2::new(
                c[0] * BARN_CELL_M - 4.5 - BARN_CELL_M / 2.0,
                c[1] * BARN_CELL_M + 5.0 + BARN_CELL_M / 2.0,
            ) + BARN_OFFSET
        };
        let mut out = vec![BARN_START_GAZEBO.position() + BARN_OFFSET];
        out.extend(self.paths[index].iter().map(cell));
        out.push(BARN_GOAL_GAZEBO + BARN_OFFSET);
        out
    }

    /// Length of [`BarnDataset::reference_path`], metres.
    pub fn reference_length_m(&self, index: usize) -> f64 {
        self.reference_path(index)
            .windows(2)
            .map(|w| w[0].dist(w[1]))
            .sum()
    }

    /// The challenge's optimal time `OT` of world `index`: the reference
    /// path's length at [`BARN_OT_SPEED`], seconds.
    pub fn optimal_time_s(&self, index: usize) -> f64 {
        self.reference_length_m(index) / BARN_OT_SPEED
    }

    /// Difficulty of world `index`: the mean, over the reference path's
    /// cells, of the distance from the cell to the surface of the closest
    /// cylinder, metres (Perille et al.'s "distance to closest obstacle",
    /// averaged along the path as their `difficulty_quant.py` does; we
    /// measure it in the plane rather than by a search over grid cells).
    /// Smaller is harder.
    pub fn closest_obstacle_m(&self, index: usize) -> f64 {
        let cyl = self.cylinders(index);
        let path = self.reference_path(index);
        let cells = &path[1..path.len() - 1];
        if cells.is_empty() {
            return f64::NAN;
        }
        let sum: f64 = cells
            .iter()
            .map(|p| {
                cyl.iter()
                    .map(|c| c.dist(*p) - self.cylinder_radius_m)
                    .fold(f64::INFINITY, f64::min)
                    .max(0.0)
            })
            .sum();
        sum / cells.len() as f64
    }

    /// World `index` with `runs` copies of the challenge's start/goal pair
    /// (run `r` is pair `r`; runs differ only in their episode seed, so in
    /// sensor noise). `cfg` should be [`barn_sim_config`]'s.
    pub fn world(&self, index: usize, cfg: &SimConfig, runs: usize) -> Result<World, SimError> {
        Self::check_index(index)?;
        cfg.validate()?;
        let r = self.cylinder_radius_m;
        let circles = self
            .cylinders(index)
            .into_iter()
            .map(|center| Circle {
                center,
                radius: r,
                landmark: None,
            })
            .collect();
        let mut world = World::new(
            format!("barn world {index}"),
            Vec2::new(0.0, 0.0),
            BARN_ARENA,
            circles,
            vec![],
            vec![],
            None,
            None,
        );
        let s = BARN_START_GAZEBO;
        let start = Pose2::new(s.x + BARN_OFFSET.x, s.y + BARN_OFFSET.y, s.theta);
        let pair = (start, BARN_GOAL_GAZEBO + BARN_OFFSET);
        // One pair, planned once, repeated: runs differ only in their seeds.
        let one = assign_pairs(&world, cfg, &[pair])?;
        world.pairs = one.repeat(runs.max(1));
        Ok(world)
    }

    /// The challenge's 50 test worlds: every sixth index, 0, 6, ..., 294.
    pub fn test_worlds() -> Vec<usize> {
        (0..BARN_WORLDS).step_by(6).collect()
    }
}

/// `base` with the challenge's protocol and the Jackal's body, limits and
/// LiDAR (the rest, odometry noise, camera, faults, stays as given):
/// - success within 1 m of the goal, a collision ends the run, 100 s limit
///   (the time limit is `max(min_time_limit_s, factor * shortest / v_max)`:
///   factor 1 keeps the second term under 10 s in every BARN world, so the
///   limit is the 100 s floor);
/// - the Jackal (Clearpath's published description): 0.508 x 0.430 m, top
///   speed 2.0 m/s (and 4 rad/s, as `jackal_control`'s limits). Our robot is a disk: radius 0.215 m, half the Jackal's
///   width, so it fits where the real one fits going straight but its
///   corners do not sweep wider in a turn (the challenge's costmap
///   footprint, 0.42 x 0.33 m, is smaller still). The accelerations, 2
///   m/s^2 and 6 rad/s^2, are ours (the Jackal's controller allows more);
/// - LiDAR: the challenge's simulated front laser (`JACKAL_LASER_MODEL=ust10`
///   in its `run.py`; the Hokuyo UST-10 of `jackal_description`): 270
///   degrees centred on the heading, 720 beams, 0.1-30 m, Gaussian noise
///   0.001 m.
pub fn barn_sim_config(base: &SimConfig) -> SimConfig {
    let mut c = base.clone();
    c.episode.goal_radius = 1.0;
    c.episode.min_time_limit_s = 100.0;
    c.episode.time_limit_factor = 1.0;
    c.robot.end_on_collision = true;
    c.robot.limits.radius = 0.215;
    c.robot.limits.v_max = 2.0;
    c.robot.limits.w_max = 4.0;
    c.robot.limits.acc_v = 2.0;
    c.robot.limits.acc_w = 6.0;
    c.lidar.fov_deg = 270.0;
    c.lidar.beams = 720;
    c.lidar.range_min = 0.1;
    c.lidar.range_max = 30.0;
    c.lidar.noise_sd = 0.001;
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dataset_parses_and_every_world_builds() {
        let d = BarnDataset::embedded();
        let cfg = barn_sim_config(&SimConfig::default());
        for i in [0, 6, 150, 299] {
            let w = d.world(i, &cfg, 3).unwrap();
            assert_eq!(w.pairs.len(), 3);
            assert!(
                w.circles.len() >= 181 && w.circles.len() <= 365,
                "{}",
                w.circles.len()
            );
            let p = w.pairs[0];
            assert!((p.start.position() - Vec2::new(4.0, 4.0)).norm() < 1e-12);
            assert!((p.goal - Vec2::new(4.0, 14.0)).norm() < 1e-12);
            // The field has a way through for a Jackal-sized disk.
            assert!(p.shortest_path_m.is_finite() && p.shortest_path_m >= 10.0);
        }
        assert!(BarnDataset::check_index(300).is_err());
        assert_eq!(BarnDataset::test_worlds().len(), 50);
    }

    #[test]
    fn optimal_times_match_the_challenge() {
        let d = BarnDataset::embedded();
        let ots: Vec<f64> = BarnDataset::test_worlds()
            .into_iter()
            .map(|i| d.optimal_time_s(i))
            .collect();
        let mean = ots.iter().sum::<f64>() / ots.len() as f64;
        // The shared README: mean OT 5.8 s on the test worlds; every path
        // is at least the 10 m start-goal line.
        assert!((mean - 5.80).abs() < 0.01, "{mean}");
        assert!(ots.iter().all(|&t| t >= 5.0));
        // Difficulty: path cells keep at least two cells from a cylinder
        // centre, and no path runs in the open.
        for i in BarnDataset::test_worlds() {
            let c = d.closest_obstacle_m(i);
            assert!((0.2..1.5).contains(&c), "world {i}: {c}");
        }
    }

    #[test]
    fn bad_dataset_files_are_refused() {
        assert!(BarnDataset::parse("{}", "{}").is_err());
        let w = r#"{"cylinder_radius_m":0.075,"worlds":{"0":[[0,0]]}}"#;
        let e = BarnDataset::parse(w, r#"{"paths":{}}"#).unwrap_err();
        assert!(e.contains("world 1 is missing"), "{e}");
    }
}
