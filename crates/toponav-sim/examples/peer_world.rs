//! Our side of the ir-sim peer comparison (issue 7, `bench/run`): the
//! simulator step in a 40 m x 40 m world of `n` random circles, one
//! differential-drive robot, a 180-beam 20 m LiDAR, dt 0.1 s, coverage off.
//!
//! `peer_world N [STEPS] [WARMUP] [SEED] [--dump FILE]` prints
//! `{"peer": "toponav-sim", "version": ..., "obstacles": N, "steps": K, "steps_per_s": ...}`.
//! `--dump FILE` also writes the world (circles, wall polygons, start pose,
//! goal) as JSON so that `bench/irsim_steps.py --world FILE` builds the same one.

use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;
use toponav_core::{Pose2, Twist, Vec2};
use toponav_sim::scenario::{free_start, random_circles};
use toponav_sim::world::{StartGoal, World};
use toponav_sim::{Env, SimConfig};

fn dump(world: &World, start: Pose2, goal: Vec2, robot_radius: f64, path: &str) {
    let mut s = String::new();
    let _ = write!(
        s,
        "{{\"size\": [{}, {}], \"robot_radius\": {}, \"start\": [{}, {}, {}], \"goal\": [{}, {}], \"circles\": [",
        world.max.x - world.min.x,
        world.max.y - world.min.y,
        robot_radius,
        start.x,
        start.y,
        start.theta,
        goal.x,
        goal.y
    );
    for (i, c) in world.circles.iter().enumerate() {
        let sep = if i == 0 { "" } else { ", " };
        let _ = write!(s, "{sep}[{}, {}, {}]", c.center.x, c.center.y, c.radius);
    }
    s.push_str("], \"polygons\": [");
    for (i, p) in world.polygons.iter().enumerate() {
        s.push_str(if i == 0 { "[" } else { ", [" });
        for (j, v) in p.vertices.iter().enumerate() {
            let sep = if j == 0 { "" } else { ", " };
            let _ = write!(s, "{sep}[{}, {}]", v.x, v.y);
        }
        s.push(']');
    }
    s.push_str("]}\n");
    std::fs::write(path, s).expect("write world dump");
}

fn main() {
    let mut pos = Vec::new();
    let mut dump_path = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--dump" {
            dump_path = args.next();
        } else {
            pos.push(a);
        }
    }
    let num = |i: usize, d: u64| pos.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let n = num(0, 200) as usize;
    let steps = num(1, 20_000) as usize;
    let warmup = num(2, 1_000) as usize;
    let seed = num(3, 1);

    let mut cfg = SimConfig::default();
    cfg.lidar.beams = 180;
    cfg.lidar.range_max = 20.0;
    cfg.robot.limits.dt = 0.1;

    let mut world = random_circles(40.0, n, seed);
    let start = free_start(&world, cfg.robot.limits.radius, 0.3);
    let goal = world.max - Vec2::new(1.0, 1.0);
    if let Some(p) = &dump_path {
        dump(&world, start, goal, cfg.robot.limits.radius, p);
    }
    world.pairs = vec![StartGoal {
        start,
        goal,
        shortest_path_m: 1e6,
    }];
    let world = Arc::new(world);
    let mut env = Env::new(world, cfg).expect("env");
    env.set_coverage_enabled(false);
    env.reset(0, 0).expect("reset");

    let mut k = 0usize;
    let mut resets = 0usize;
    let mut run = |count: usize, env: &mut Env| {
        for _ in 0..count {
            // Wander as `toponav bench` does: w flips sign every 50 steps.
            let wz = if (k / 50).is_multiple_of(2) {
                0.6
            } else {
                -0.6
            };
            let out = env.step(Twist::new(0.8, wz));
            if out.terminated || out.truncated {
                env.reset(0, 0).expect("reset");
                resets += 1;
            }
            k += 1;
        }
    };
    run(warmup, &mut env);
    let t0 = Instant::now();
    run(steps, &mut env);
    let dt = t0.elapsed().as_secs_f64();
    let scan_sum: f64 = env.observation().map_or(0.0, |o| {
        o.scan
            .ranges
            .iter()
            .filter(|r| r.is_finite())
            .map(|&r| r as f64)
            .sum()
    });
    println!(
        "{{\"peer\": \"toponav-sim\", \"version\": \"{}\", \"obstacles\": {n}, \"steps\": {steps}, \"steps_per_s\": {:.1}, \"resets\": {resets}, \"last_scan_range_sum\": {:.3}}}",
        env!("CARGO_PKG_VERSION"),
        steps as f64 / dt,
        scan_sum
    );
}
