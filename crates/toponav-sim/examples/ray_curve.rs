//! LiDAR rays per second against the number of obstacles (issue 7; run by
//! `bench/run`): 200 m x 200 m worlds of `random_circles` with the
//! obstacle counts given (default 50 200 1000 5000 20000), the default
//! LiDAR (360 beams, 30 m, noise on), 256 free poses, one thread, as
//! `toponav bench`'s `lidar.rays_per_s` figures. One JSON line per count.
//!
//! `ray_curve [SCANS] [N...]`

use rand::SeedableRng;
use std::time::Instant;
use toponav_core::{LaserScan, Pose2, Vec2};
use toponav_sim::config::LidarConfig;
use toponav_sim::scenario::random_circles;
use toponav_sim::sensors::Lidar;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scans: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5000);
    let mut sizes: Vec<usize> = args[2.min(args.len())..]
        .iter()
        .filter_map(|s| s.parse().ok())
        .collect();
    if sizes.is_empty() {
        sizes = vec![50, 200, 1000, 5000, 20_000];
    }
    let cfg = LidarConfig::default();
    let lidar = Lidar::new(&cfg);
    for n in sizes {
        let world = random_circles(200.0, n, 2);
        let mut poses = Vec::new();
        let mut k = 0u64;
        while poses.len() < 256 {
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
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut scan = LaserScan::default();
        let mut hits = 0usize;
        // Warm-up: one pass over the poses.
        for p in &poses {
            lidar.scan_into(&world, *p, Default::default(), &mut rng, &mut scan);
        }
        let t0 = Instant::now();
        for i in 0..scans {
            lidar.scan_into(
                &world,
                poses[i % poses.len()],
                Default::default(),
                &mut rng,
                &mut scan,
            );
            hits += scan.ranges.iter().filter(|r| r.is_finite()).count();
        }
        let dt = t0.elapsed().as_secs_f64();
        let rays = scans * cfg.beams;
        println!(
            "{{\"peer\": \"toponav-sim\", \"bench\": \"ray_curve\", \"obstacles\": {n}, \"world_m\": 200, \"beams\": {}, \"range_m\": {}, \"scans\": {scans}, \"rays_per_s\": {:.1}, \"hit_fraction\": {:.4}}}",
            cfg.beams,
            cfg.range_max,
            rays as f64 / dt,
            hits as f64 / rays as f64
        );
    }
}
