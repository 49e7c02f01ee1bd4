//! Regression: the planner must not deadlock next to an obstacle.
//!
//! Geometry of the `open` scenario where the `toponav-heuristic` method
//! stalled for the rest of the episode: robot at world (7.4117, 0.8349)
//! facing 1.88 rad, a tree at (7.927, 1.240) (a circle of radius 0.3 here,
//! so its surface is 0.3554 m from the robot centre; the reject distance is
//! 0.35), about 70° to the right of the heading and slightly ahead of abeam,
//! the arena wall along y = 0 and the goal at robot-frame (-0.2, -6.4),
//! behind on the right. Only the turn-in-place samples were valid and the
//! chosen turn was ~0 rad/s, for ever.
//!
//! The closed loop here is tiny: obstacle points are re-sampled from the
//! world geometry (a circle and a line) every 0.1 s control period, the
//! command is applied with the acceleration limits over ten sub-steps of
//! unicycle motion, and the exact clearance is checked at every sub-step.
//! Variants move the tree along its bearing (clearances outside and inside
//! the margin), turn the start heading in 30° steps and add lidar-like range
//! noise (which is how the robot of the report saw itself inside its margin).

mod common;

use common::Lcg;
use std::f64::consts::PI;
use toponav_core::{Pose2, Twist, Vec2};
use toponav_nav::dwa::arc_pose;
use toponav_nav::{DwaConfig, DwaPlanner};

const DT: f64 = 0.1;
const SUBSTEPS: usize = 10;
const TREE_RADIUS: f64 = 0.3;
const ROBOT: Vec2 = Vec2::new(7.4117, 0.8349);
const HEADING: f64 = 1.88;
const TREE: Vec2 = Vec2::new(7.927, 1.240);
/// Goal, robot frame at the reported pose.
const GOAL_ROBOT: Vec2 = Vec2::new(-0.2, -6.4);
/// Time allowed to get more than `ESCAPE` metres from the start, seconds.
const TIME_LIMIT: f64 = 10.0;
const ESCAPE: f64 = 1.0;

/// Obstacles in world coordinates: one tree and the wall `y = 0`.
struct World {
    tree: Vec2,
    /// Range noise amplitude, metres: each point moves by up to this much
    /// along its bearing from the robot, as a lidar's range error (0: exact).
    noise: f64,
}

impl World {
    /// Exact distance from `p` (robot centre) to the nearest obstacle surface.
    fn clearance(&self, p: Vec2) -> f64 {
        (p.dist(self.tree) - TREE_RADIUS).min(p.y)
    }

    /// Obstacle points, robot frame of `pose`: the tree's circle every
    /// ~5 mm and the wall every 2 cm within 6 m of the robot.
    fn points(&self, pose: Pose2, rng: &mut Lcg, out: &mut Vec<Vec2>) {
        out.clear();
        let n = 400;
        for i in 0..n {
            let a = 2.0 * PI * i as f64 / n as f64;
            out.push(pose.inverse_transform(self.tree + Vec2::from_angle(a) * TREE_RADIUS));
        }
        let x0 = (pose.x - 6.0).floor();
        for i in 0..=600 {
            out.push(pose.inverse_transform(Vec2::new(x0 + i as f64 * 0.02, 0.0)));
        }
        if self.noise > 0.0 {
            for p in out.iter_mut() {
                let r = p.norm();
                *p = *p * ((r + self.noise * (2.0 * rng.next() - 1.0)) / r);
            }
        }
    }
}

#[derive(Debug)]
struct Outcome {
    /// Time at which the robot first was more than `ESCAPE` from its start.
    escaped_at: Option<f64>,
    /// Smallest exact clearance over every sub-step, metres.
    min_clearance: f64,
    final_pose: Pose2,
    /// Cycles in which only turns in place were valid, and how many of
    /// them commanded no turn.
    turn_only_cycles: usize,
    turn_only_still: usize,
    /// Longest run of consecutive cycles at rest (no motion at all).
    longest_rest: usize,
}

/// Runs the planner in closed loop from `start` (at rest) towards the world
/// goal `goal` until the robot is `ESCAPE` from the start or `TIME_LIMIT`.
fn run(world: &World, start: Pose2, goal: Vec2, seed: u64) -> Outcome {
    let cfg = DwaConfig::default();
    let (acc_v, acc_w) = (cfg.limits.acc_v, cfg.limits.acc_w);
    let mut planner = DwaPlanner::new(cfg).expect("default config is valid");
    let mut rng = Lcg(seed);
    let (mut pose, mut twist) = (start, Twist::ZERO);
    let mut obstacles = Vec::new();
    let mut out = Outcome {
        escaped_at: None,
        min_clearance: world.clearance(start.position()),
        final_pose: start,
        turn_only_cycles: 0,
        turn_only_still: 0,
        longest_rest: 0,
    };
    let mut rest = 0;
    let steps = (TIME_LIMIT / DT).round() as u64;
    for k in 0..steps {
        world.points(pose, &mut rng, &mut obstacles);
        let d = planner.compute(twist, pose.inverse_transform(goal), &obstacles);
        let turn_only = d.n_valid > 0
            && planner
                .generator()
                .iter()
                .zip(planner.total_costs())
                .all(|(t, c)| c.is_infinite() || t.twist.v == 0.0);
        if turn_only {
            out.turn_only_cycles += 1;
            out.turn_only_still += (d.twist.w == 0.0) as usize;
        }
        let cmd = d.twist;
        let h = DT / SUBSTEPS as f64;
        for _ in 0..SUBSTEPS {
            twist.v += (cmd.v - twist.v).clamp(-acc_v * h, acc_v * h);
            twist.w += (cmd.w - twist.w).clamp(-acc_w * h, acc_w * h);
            pose = pose.compose(&arc_pose(twist.v, twist.w, h));
            out.min_clearance = out.min_clearance.min(world.clearance(pose.position()));
        }
        rest = if twist == Twist::ZERO { rest + 1 } else { 0 };
        out.longest_rest = out.longest_rest.max(rest);
        out.final_pose = pose;
        if pose.position().dist(start.position()) > ESCAPE {
            out.escaped_at = Some((k + 1) as f64 * DT);
            break;
        }
    }
    out
}

/// The goal in world coordinates (the same for every variant).
fn world_goal() -> Vec2 {
    Pose2::new(ROBOT.x, ROBOT.y, HEADING).transform(GOAL_ROBOT)
}

/// The tree moved along its bearing from the robot so that its surface is
/// `clearance` metres from the robot centre.
fn tree_at(clearance: f64) -> Vec2 {
    let dir = (TREE - ROBOT) * (1.0 / TREE.dist(ROBOT));
    ROBOT + dir * (clearance + TREE_RADIUS)
}

/// Problems of one run, empty if it passed.
fn problems(o: &Outcome) -> Vec<String> {
    let mut p = Vec::new();
    if o.escaped_at.is_none() {
        p.push(format!(
            "still within {ESCAPE} m of the start after {TIME_LIMIT} s, at {:?}",
            o.final_pose
        ));
    }
    if o.min_clearance < 0.3 {
        p.push(format!(
            "came within {:.4} m of an obstacle",
            o.min_clearance
        ));
    }
    if o.turn_only_still > 0 {
        p.push(format!(
            "stood still in {} of {} cycles where only turns were valid",
            o.turn_only_still, o.turn_only_cycles
        ));
    }
    if o.longest_rest > 1 {
        p.push(format!("at rest for {} cycles in a row", o.longest_rest));
    }
    p
}

/// Runs every start heading (0°, 30°, ..., 330°) for each
/// `(clearance, noise)` and fails listing every run that did not pass.
fn sweep(cases: &[(f64, f64)]) {
    let mut failures = Vec::new();
    for &(clearance, noise) in cases {
        for k in 0..12 {
            let w = World {
                tree: tree_at(clearance),
                noise,
            };
            let start = Pose2::new(ROBOT.x, ROBOT.y, k as f64 * PI / 6.0);
            let o = run(&w, start, world_goal(), 7 + k);
            let name = format!("clearance {clearance} noise {noise} heading {}°", k * 30);
            eprintln!(
                "{name}: escaped at {:?} s, min clearance {:.4} m, turn-only cycles {}",
                o.escaped_at, o.min_clearance, o.turn_only_cycles
            );
            let p = problems(&o);
            if !p.is_empty() {
                failures.push(format!("{name}: {}", p.join("; ")));
            }
        }
    }
    assert!(failures.is_empty(), "failed:\n{}", failures.join("\n"));
}

#[test]
fn geometry_matches_the_report() {
    let start = Pose2::new(ROBOT.x, ROBOT.y, HEADING);
    let tree_robot = start.inverse_transform(TREE);
    // Ahead-right of the robot, about 70 degrees off its heading.
    assert!((tree_robot.x - 0.229).abs() < 1e-3 && (tree_robot.y + 0.614).abs() < 1e-3);
    let w = World {
        tree: TREE,
        noise: 0.0,
    };
    let c = w.clearance(ROBOT);
    assert!((c - 0.3554).abs() < 1e-3, "{c}");
    assert!(
        (w.clearance(ROBOT) - ROBOT.y).abs() > 0.4,
        "the wall is farther"
    );
    assert!((tree_at(0.36).dist(ROBOT) - 0.66).abs() < 1e-12);
    let g = start.inverse_transform(world_goal());
    assert!(g.dist(GOAL_ROBOT) < 1e-9);
}

#[test]
fn leaves_the_reported_stall_pose() {
    let start = Pose2::new(ROBOT.x, ROBOT.y, HEADING);
    let mut failures = Vec::new();
    // Exact points, then the simulator's lidar noise (0.01 m sd) and more.
    for (noise, seed) in [(0.0, 0), (0.01, 1), (0.01, 2), (0.02, 3)] {
        let w = World { tree: TREE, noise };
        let o = run(&w, start, world_goal(), seed);
        eprintln!("reported pose, noise {noise}: {o:?}");
        let p = problems(&o);
        if !p.is_empty() {
            failures.push(format!("noise {noise} seed {seed}: {}", p.join("; ")));
        }
    }
    assert!(failures.is_empty(), "failed:\n{}", failures.join("\n"));
}

#[test]
fn leaves_the_tree_at_every_clearance_and_heading() {
    sweep(&[(0.351, 0.0), (0.3554, 0.0), (0.36, 0.0), (0.40, 0.0)]);
}

#[test]
fn leaves_the_tree_from_inside_the_margin() {
    sweep(&[(0.32, 0.0), (0.33, 0.0), (0.34, 0.0), (0.349, 0.0)]);
}

#[test]
fn leaves_the_tree_with_noisy_ranges() {
    sweep(&[(0.34, 0.01), (0.351, 0.01), (0.36, 0.02), (0.40, 0.01)]);
}

/// Exact (brute-force) smallest distance from the poses of `t` to `pts`,
/// and that of its last pose.
fn exact_clearance(poses: &[Pose2], pts: &[Vec2]) -> (f64, f64) {
    let near = |p: Vec2| pts.iter().map(|q| q.dist(p)).fold(f64::INFINITY, f64::min);
    let d_min = poses
        .iter()
        .map(|q| near(q.position()))
        .fold(f64::INFINITY, f64::min);
    (d_min, near(poses.last().expect("non-empty").position()))
}

#[test]
fn rejection_follows_the_exact_clearance() {
    // Random scenes around the thresholds: a disc of points whose surface is
    // 0.30 to 0.45 m from the robot in a random direction, plus scattered
    // points; random current velocities (at rest half the time).
    let cfg = DwaConfig::default();
    let (r, big_r) = (cfg.limits.radius, cfg.reject_distance());
    let mut planner = DwaPlanner::new(cfg.clone()).unwrap();
    let mut rng = Lcg(2024);
    let (mut checked, mut inside) = (0, 0);
    for scene in 0..120 {
        let radius = 0.05 + 0.4 * rng.next();
        let clearance = 0.3 + 0.15 * rng.next();
        let centre = Vec2::from_angle(2.0 * PI * rng.next()) * (radius + clearance);
        let mut pts: Vec<Vec2> = (0..200)
            .map(|i| centre + Vec2::from_angle(2.0 * PI * i as f64 / 200.0) * radius)
            .collect();
        for _ in 0..40 {
            let p = Vec2::new(4.0 * rng.next() - 2.0, 4.0 * rng.next() - 2.0);
            if p.norm() > 0.45 {
                pts.push(p);
            }
        }
        let current = if scene % 2 == 0 {
            Twist::ZERO
        } else {
            Twist::new(rng.next(), 4.0 * rng.next() - 2.0)
        };
        let goal = Vec2::from_angle(2.0 * PI * rng.next()) * 5.0;
        planner.compute(current, goal, &pts);
        let d0 = pts.iter().map(|q| q.norm()).fold(f64::INFINITY, f64::min);
        inside += (d0 < big_r) as usize;
        for (t, cost) in planner.generator().iter().zip(planner.total_costs()) {
            let (d_min, d_end) = exact_clearance(t.poses, &pts);
            let valid = cost.is_finite();
            // Outside the margin: exact clearance >= reject distance, and
            // nothing else, decides.
            if d0 >= big_r {
                if (d_min - big_r).abs() > 1e-9 {
                    assert_eq!(
                        valid,
                        d_min >= big_r,
                        "scene {scene} {:?} d {d_min}",
                        t.twist
                    );
                    checked += 1;
                }
                continue;
            }
            // Inside: never closer than now is always allowed (moving away,
            // sliding along, turning in place); so is a bounded dip that
            // ends farther out; anything ending closer is not.
            if d_min >= d0 + 1e-9 || d_min >= big_r {
                assert!(valid, "scene {scene}: escape {:?} rejected", t.twist);
                checked += 1;
            }
            if d_end < d0 - 1e-9 {
                assert!(!valid, "scene {scene}: {:?} ends closer", t.twist);
                checked += 1;
            }
            let floor = d0 - 0.25 * (d0 - r).min(big_r - d0).max(0.0);
            if d_min < floor - 1e-9 {
                assert!(!valid, "scene {scene}: {:?} dips to {d_min}", t.twist);
            }
        }
    }
    assert!(inside > 10 && checked > 10_000, "{inside} {checked}");
}
