//! Closed-loop corridor tests: the `dwa` agent drives a simulated unicycle
//! through a 1.2 m wide corridor (straight and L-shaped), seeing only a
//! synthetic 360-beam scan ray-cast from the true pose.
//!
//! The simulator here is deliberately tiny and independent of the crate:
//! walls are line segments, the scan is ray–segment intersection, and the
//! robot applies each command with the acceleration limits over ten
//! sub-steps of the 0.1 s control period, checking clearance at each.

use std::f64::consts::PI;
use toponav_core::{Agent, EpisodeStart, LaserScan, Observation, Odometry, Pose2, Twist, Vec2};
use toponav_nav::dwa::arc_pose;
use toponav_nav::{DwaAgent, DwaConfig};

const DT: f64 = 0.1;
const SUBSTEPS: usize = 10;
const ROBOT_RADIUS: f64 = 0.3;
const GOAL_RADIUS: f64 = 0.3;
const HALF_WIDTH: f64 = 0.6;

#[derive(Debug, Clone, Copy)]
struct Segment(Vec2, Vec2);

impl Segment {
    fn distance(&self, p: Vec2) -> f64 {
        let e = self.1 - self.0;
        let t = ((p - self.0).dot(e) / e.norm_sq()).clamp(0.0, 1.0);
        (self.0 + e * t).dist(p)
    }

    /// Distance along the ray `o + t d` (unit `d`) to this segment, if hit.
    fn ray(&self, o: Vec2, d: Vec2) -> Option<f64> {
        let e = self.1 - self.0;
        let den = d.cross(e);
        if den.abs() < 1e-12 {
            return None;
        }
        let ao = self.0 - o;
        let t = ao.cross(e) / den;
        let s = ao.cross(d) / den;
        (t >= 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
    }
}

fn seg(ax: f64, ay: f64, bx: f64, by: f64) -> Segment {
    Segment(Vec2::new(ax, ay), Vec2::new(bx, by))
}

/// 360 beams over the full circle, REP-117 `+inf` beyond `range_max`.
fn scan(walls: &[Segment], pose: Pose2, seq: u64) -> LaserScan {
    let (range_min, range_max) = (0.05f32, 10.0f32);
    let n = 360;
    let inc = 2.0 * PI / n as f64;
    let ranges = (0..n)
        .map(|i| {
            let d = Vec2::from_angle(pose.theta - PI + i as f64 * inc);
            let r = walls
                .iter()
                .filter_map(|w| w.ray(pose.position(), d))
                .fold(f64::INFINITY, f64::min);
            if r <= range_max as f64 {
                r as f32
            } else {
                f32::INFINITY
            }
        })
        .collect();
    LaserScan {
        header: toponav_core::Header {
            stamp: seq as f64 * DT,
            seq,
        },
        angle_min: -PI,
        angle_increment: inc,
        range_min,
        range_max,
        ranges,
    }
}

struct Outcome {
    reached: bool,
    time: f64,
    min_clearance: f64,
    final_pose: Pose2,
    final_twist: Twist,
}

/// Runs the agent from `start` towards `goal` for at most `time_limit`
/// seconds (plus `settle` seconds after reaching the goal).
fn run(walls: &[Segment], start: Pose2, goal: Vec2, time_limit: f64, settle: f64) -> Outcome {
    run_with(DwaConfig::default(), walls, start, goal, time_limit, settle)
}

fn run_with(
    cfg: DwaConfig,
    walls: &[Segment],
    start: Pose2,
    goal: Vec2,
    time_limit: f64,
    settle: f64,
) -> Outcome {
    let (acc_v, acc_w) = (cfg.limits.acc_v, cfg.limits.acc_w);
    let mut agent = DwaAgent::new(cfg).expect("default config is valid");
    agent.reset(&EpisodeStart {
        goal,
        goal_radius: GOAL_RADIUS,
        dt: DT,
        seed: 0,
    });
    let clearance = |p: Pose2| {
        walls
            .iter()
            .map(|w| w.distance(p.position()))
            .fold(f64::INFINITY, f64::min)
    };
    let (mut pose, mut twist) = (start, Twist::ZERO);
    let mut min_clearance = clearance(pose);
    let mut reached_at = None;
    let steps = ((time_limit + settle) / DT).round() as u64;
    for k in 0..steps {
        let t = k as f64 * DT;
        if reached_at.is_none() && pose.position().dist(goal) <= GOAL_RADIUS {
            reached_at = Some(t);
        }
        match reached_at {
            Some(r) if t >= r + settle => break,
            None if t >= time_limit => break,
            _ => {}
        }
        let obs = Observation {
            time: t,
            scan: scan(walls, pose, k),
            odom: Odometry {
                pose,
                twist,
                ..Odometry::default()
            },
            goal,
            ..Observation::default()
        };
        let cmd = agent.act(&obs);
        if pose.position().dist(goal) <= GOAL_RADIUS {
            assert_eq!(cmd, Twist::ZERO, "inside the goal radius the agent stops");
        }
        let h = DT / SUBSTEPS as f64;
        for _ in 0..SUBSTEPS {
            twist.v += (cmd.v - twist.v).clamp(-acc_v * h, acc_v * h);
            twist.w += (cmd.w - twist.w).clamp(-acc_w * h, acc_w * h);
            pose = pose.compose(&arc_pose(twist.v, twist.w, h));
            min_clearance = min_clearance.min(clearance(pose));
        }
    }
    Outcome {
        reached: reached_at.is_some(),
        time: reached_at.unwrap_or(f64::INFINITY),
        min_clearance,
        final_pose: pose,
        final_twist: twist,
    }
}

/// Straight corridor along +x: `y ∈ [-0.6, 0.6]`, `x ∈ [-1, 15]`, closed
/// behind the start, open at the far end.
fn straight_corridor() -> Vec<Segment> {
    vec![
        seg(-1.0, -HALF_WIDTH, 15.0, -HALF_WIDTH),
        seg(-1.0, HALF_WIDTH, 15.0, HALF_WIDTH),
        seg(-1.0, -HALF_WIDTH, -1.0, HALF_WIDTH),
    ]
}

/// L-shaped corridor: 8 m east along `y = 0`, then 8 m north along `x = 7.5`,
/// 1.2 m wide throughout (15 m of centreline from start to goal area).
fn l_corridor() -> Vec<Segment> {
    let (cx, top) = (7.5, 8.0);
    vec![
        seg(-1.0, -HALF_WIDTH, cx + HALF_WIDTH, -HALF_WIDTH), // outer, south
        seg(cx + HALF_WIDTH, -HALF_WIDTH, cx + HALF_WIDTH, top), // outer, east
        seg(-1.0, HALF_WIDTH, cx - HALF_WIDTH, HALF_WIDTH),   // inner, north
        seg(cx - HALF_WIDTH, HALF_WIDTH, cx - HALF_WIDTH, top), // inner, west
        seg(-1.0, -HALF_WIDTH, -1.0, HALF_WIDTH),             // behind the start
    ]
}

fn check(name: &str, o: &Outcome, time_limit: f64) {
    eprintln!(
        "{name}: reached={} time={:.1}s min_clearance={:.3}m final={:?}",
        o.reached, o.time, o.min_clearance, o.final_pose
    );
    assert!(
        o.reached,
        "{name}: did not reach the goal within {time_limit} s"
    );
    assert!(o.time <= time_limit);
    assert!(
        o.min_clearance >= ROBOT_RADIUS,
        "{name}: robot centre came within {:.3} m of a wall",
        o.min_clearance
    );
    // Stronger: the 0.05 m safety margin holds to within 1 cm (the planner
    // rolls out constant velocities; the robot ramps within the period).
    assert!(
        o.min_clearance >= ROBOT_RADIUS + 0.04,
        "{name}: margin violated, clearance {:.3} m",
        o.min_clearance
    );
}

#[test]
fn straight_corridor_is_traversed_without_touching_the_walls() {
    let walls = straight_corridor();
    let o = run(
        &walls,
        Pose2::new(0.0, 0.0, 0.0),
        Vec2::new(14.5, 0.0),
        25.0,
        0.0,
    );
    check("straight", &o, 25.0);
}

#[test]
fn straight_corridor_from_an_offset_skewed_start() {
    let walls = straight_corridor();
    for &(y, theta) in &[(0.2, 0.5), (-0.2, -0.6), (0.15, -0.3)] {
        let o = run(
            &walls,
            Pose2::new(0.0, y, theta),
            Vec2::new(14.5, 0.0),
            25.0,
            0.0,
        );
        check(&format!("skewed y={y} theta={theta}"), &o, 25.0);
    }
}

#[test]
fn l_shaped_corridor_is_traversed_without_touching_the_walls() {
    let walls = l_corridor();
    let o = run(
        &walls,
        Pose2::new(0.0, 0.0, 0.0),
        Vec2::new(7.5, 7.0),
        40.0,
        0.0,
    );
    check("L-turn", &o, 40.0);
}

#[test]
fn l_shaped_corridor_turning_right() {
    // Mirror image (y -> -y): the turn is to the right.
    let walls: Vec<Segment> = l_corridor()
        .into_iter()
        .map(|s| seg(s.0.x, -s.0.y, s.1.x, -s.1.y))
        .collect();
    let o = run(
        &walls,
        Pose2::new(0.0, 0.0, 0.0),
        Vec2::new(7.5, -7.0),
        40.0,
        0.0,
    );
    check("L-turn right", &o, 40.0);
}

/// A 15 m field of 42 square posts (0.3 to 0.8 m wide) on a jittered 2 m
/// grid, from a deterministic LCG seed.
fn posts(seed: u64) -> Vec<Segment> {
    let mut s = seed;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut walls = Vec::new();
    for i in 0..6 {
        for j in -3..=3 {
            let cx = 2.5 + i as f64 * 2.0 + rnd() - 0.5;
            let cy = j as f64 * 2.0 + rnd() - 0.5;
            let h = 0.15 + 0.25 * rnd();
            walls.push(seg(cx - h, cy - h, cx + h, cy - h));
            walls.push(seg(cx + h, cy - h, cx + h, cy + h));
            walls.push(seg(cx + h, cy + h, cx - h, cy + h));
            walls.push(seg(cx - h, cy + h, cx - h, cy - h));
        }
    }
    walls
}

#[test]
fn post_fields_are_crossed_without_collisions() {
    // Pins the default weights: with them every one of these layouts is
    // crossed (a reactive planner cannot promise that for every layout).
    for seed in [0u64, 3, 6, 10, 13, 16, 18] {
        let goal = Vec2::new(15.0, (seed as f64 * 0.37).sin() * 2.0);
        let o = run(&posts(seed), Pose2::new(0.0, 0.0, 0.0), goal, 40.0, 0.0);
        check(&format!("posts seed {seed}"), &o, 40.0);
    }
}

#[test]
fn stops_and_stays_inside_the_goal_radius() {
    // Open space except one far wall; goal 5 m ahead.
    let walls = vec![seg(-20.0, 20.0, 20.0, 20.0)];
    let goal = Vec2::new(5.0, 0.0);
    let o = run(&walls, Pose2::new(0.0, 0.0, 0.0), goal, 15.0, 3.0);
    assert!(o.reached && o.time < 10.0, "reached in {} s", o.time);
    let d = o.final_pose.position().dist(goal);
    assert!(d <= GOAL_RADIUS, "ended {d:.3} m from the goal");
    assert!(o.final_twist.v.abs() < 1e-9 && o.final_twist.w.abs() < 1e-9);
}

#[test]
fn ray_segment_intersection_and_scan_are_right() {
    let walls = straight_corridor();
    let s = scan(&walls, Pose2::new(0.0, 0.0, 0.0), 0);
    // Beam 270 points at +90°: the left wall at 0.6 m.
    assert!((s.ranges[270] - 0.6).abs() < 1e-5);
    assert!((s.ranges[90] - 0.6).abs() < 1e-5);
    // Beam 180 points straight ahead down the open corridor: no return.
    assert!(s.ranges[180].is_infinite());
    // Beam 0 points backwards at the back wall, 1 m away.
    assert!((s.ranges[0] - 1.0).abs() < 1e-5);
}
