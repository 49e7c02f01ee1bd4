//! LiDAR rays per second against the number of obstacles (issue 7; run by
//! `bench/run`): 200 m x 200 m worlds of `random_circles` with the
//! obstacle counts given (default 50 200 1000 5000 20000), the default
//! LiDAR (360 beams, 30 m, noise on), 256 free poses, one thread, as
//! `toponav bench`'s `lidar.rays_per_s` figures. One JSON line per count.
//!
//! `ray_curve [SCANS] [N...]`

use toponav_sim::bench::rays_per_s;
use toponav_sim::config::LidarConfig;
use toponav_sim::scenario::random_circles;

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
    for n in sizes {
        let world = random_circles(200.0, n, 2);
        let t = rays_per_s(&world, &cfg, scans, 1);
        println!(
            "{{\"peer\": \"toponav-sim\", \"bench\": \"ray_curve\", \"obstacles\": {n}, \"world_m\": 200, \"beams\": {}, \"range_m\": {}, \"scans\": {scans}, \"rays_per_s\": {:.1}, \"hit_fraction\": {:.4}}}",
            cfg.beams,
            cfg.range_max,
            t.rates[0],
            t.hit_fraction
        );
    }
}
