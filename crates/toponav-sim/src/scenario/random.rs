//! Random circle fields for benchmarks (the benchmarks' reference world:
//! 40 m x 40 m with 200 obstacles; 200 m worlds with 50 to 20,000).

use super::WorldBuilder;
use crate::world::{ObjectClass, World};
use rand::{Rng, SeedableRng};
use toponav_core::{Pose2, Vec2};

/// A square arena of `size` metres with `n` circles of radius 0.2-0.6 m,
/// placed uniformly (overlaps allowed), and no start/goal pairs.
pub fn random_circles(size: f64, n: usize, seed: u64) -> World {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut b = WorldBuilder::square(size);
    for _ in 0..n {
        let r = rng.random_range(0.2..0.6);
        let c = Vec2::new(rng.random_range(r..size - r), rng.random_range(r..size - r));
        b.circle_of(&mut rng, c, r, ObjectClass::Rock);
    }
    b.build(format!("random {n} circles in {size} m"), 0.25, 0.5)
}

/// A start pose near the arena centre with `clearance` metres around a robot
/// of radius `r` (a golden-angle spiral outwards), heading 0; the centre if
/// none is found. Benchmarks use it to place the robot.
pub fn free_start(world: &World, r: f64, clearance: f64) -> Pose2 {
    let c = world.min + world.extent() * 0.5;
    for k in 0..10_000 {
        let a = k as f64 * 2.399_963;
        let p = c + Vec2::from_angle(a) * (0.05 * k as f64).sqrt();
        if world.is_free(p, r + clearance) {
            return Pose2::new(p.x, p.y, 0.0);
        }
    }
    Pose2::new(c.x, c.y, 0.0)
}
