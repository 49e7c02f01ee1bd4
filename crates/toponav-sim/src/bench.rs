//! Timing the LiDAR, shared by `toponav bench` (`lidar.rays_per_s.*`) and
//! the `ray_curve` example that `bench/run` draws the curve with.

use crate::config::LidarConfig;
use crate::sensors::Lidar;
use crate::world::World;
use rand::SeedableRng;
use std::time::Instant;
use toponav_core::{LaserScan, Pose2, Vec2};

/// Scan poses of a timing run: free poses (0.3 m clearance) on a
/// low-discrepancy sequence over the world.
const POSES: usize = 256;

/// What [`rays_per_s`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct RayTiming {
    /// Rays per second of each timed repetition, one thread.
    pub rates: Vec<f64>,
    /// Fraction of beams that returned a finite range (from the untimed
    /// warm-up pass over the poses).
    pub hit_fraction: f64,
}

/// Casts `scans` scans of a LiDAR with `cfg` in `world`, `repeats` times
/// after one untimed pass over the poses, on the calling thread.
pub fn rays_per_s(world: &World, cfg: &LidarConfig, scans: usize, repeats: usize) -> RayTiming {
    let lidar = Lidar::new(cfg);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut poses = Vec::new();
    let mut k = 0u64;
    while poses.len() < POSES && k < 1_000_000 {
        k += 1;
        let p = world.min
            + Vec2::new(
                (k as f64 * 0.618_034).fract() * world.extent().x,
                (k as f64 * 0.414_214).fract() * world.extent().y,
            );
        if world.is_free(p, 0.3) {
            poses.push(Pose2::new(p.x, p.y, k as f64));
        }
    }
    let mut scan = LaserScan::default();
    let mut hits = 0usize;
    for p in &poses {
        lidar.scan_into(world, *p, Default::default(), &mut rng, &mut scan);
        hits += scan.ranges.iter().filter(|r| r.is_finite()).count();
    }
    let hit_fraction = hits as f64 / (poses.len() * cfg.beams).max(1) as f64;
    let mut rates = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let t0 = Instant::now();
        for i in 0..scans {
            let pose = poses[i % poses.len().max(1)];
            lidar.scan_into(world, pose, Default::default(), &mut rng, &mut scan);
        }
        rates.push((scans * cfg.beams) as f64 / t0.elapsed().as_secs_f64().max(1e-12));
    }
    RayTiming {
        rates,
        hit_fraction,
    }
}
