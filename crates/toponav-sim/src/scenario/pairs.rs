//! Start/goal sampling with a grid planner proving that a path exists.

use crate::config::SimConfig;
use crate::error::SimError;
use crate::planner::{polyline_length, GridPlanner};
use crate::world::{StartGoal, World};
use rand::Rng;
use toponav_core::{Pose2, Vec2};

/// Samples `n` start/goal pairs in the largest free component, each with a
/// collision-free path whose straight-line length lies within the configured
/// fraction of the arena size.
pub fn sample_pairs<R: Rng>(
    world: &World,
    cfg: &SimConfig,
    rng: &mut R,
    n: usize,
) -> Result<Vec<StartGoal>, SimError> {
    let g = GridPlanner::for_world(world, cfg);
    let comp = g.largest_component().ok_or_else(|| {
        let e = world.extent();
        SimError::NoPath(format!(
            "{}: no free space for the robot: field `sim.robot.radius` = {} m leaves no \
             cell of the {:.1} x {:.1} m arena free of obstacles and walls (a radius well \
             under half the narrowest passage is needed)",
            world.name, cfg.robot.limits.radius, e.x, e.y
        ))
    })?;
    let ext = world.extent();
    let size = ext.x.min(ext.y);
    let (dmin, dmax) = (
        cfg.scenario.min_goal_distance_frac * size,
        cfg.scenario.max_goal_distance_frac * size,
    );
    let r = cfg.robot.limits.radius;
    let sample_point = |rng: &mut R, clearance: f64| -> Option<Vec2> {
        for _ in 0..1000 {
            let p = Vec2::new(
                rng.random_range(world.min.x..world.max.x),
                rng.random_range(world.min.y..world.max.y),
            );
            if g.cell_of(p).is_some_and(|k| g.component[k] == comp)
                && world.is_free(p, r + clearance)
            {
                return Some(p);
            }
        }
        None
    };
    let mut out = Vec::with_capacity(n);
    let mut attempts = 0;
    while out.len() < n {
        attempts += 1;
        if attempts > 200 * n.max(1) {
            return Err(SimError::NoPath(format!(
                "{}: found only {} of {n} start/goal pairs {dmin:.1}-{dmax:.1} m apart",
                world.name,
                out.len()
            )));
        }
        let Some(s) = sample_point(rng, 0.3) else {
            continue;
        };
        let Some(goal) = sample_point(rng, 0.1) else {
            continue;
        };
        let d = s.dist(goal);
        if d < dmin || d > dmax {
            continue;
        }
        let Some(path) = g.shortest_path(s, goal) else {
            continue;
        };
        let theta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        out.push(StartGoal {
            start: Pose2::new(s.x, s.y, theta),
            goal,
            shortest_path_m: polyline_length(&path),
        });
    }
    Ok(out)
}

/// Checks user-given pairs (from a world file or `--start/--goal`) and fills
/// in their shortest path lengths; an unreachable pair is an error, and so
/// is a goal within `sim.episode.goal_radius` of its start (the episode
/// would be "solved" before the robot moved, with an SPL of 0 / 0).
pub fn assign_pairs(
    world: &World,
    cfg: &SimConfig,
    pairs: &[(Pose2, Vec2)],
) -> Result<Vec<StartGoal>, SimError> {
    let g = GridPlanner::for_world(world, cfg);
    pairs
        .iter()
        .enumerate()
        .map(|(i, &(start, goal))| {
            let gap = start.position().dist(goal);
            if gap.is_nan() || gap <= cfg.episode.goal_radius {
                return Err(SimError::NoPath(format!(
                    "{}: goal {i} ({:.2}, {:.2}) is {gap:.2} m from its start, within the goal radius \
                     (sim.episode.goal_radius = {} m): the pair tests nothing",
                    world.name, goal.x, goal.y, cfg.episode.goal_radius
                )));
            }
            let inside = |p: Vec2| {
                p.x >= world.min.x && p.x <= world.max.x && p.y >= world.min.y && p.y <= world.max.y
            };
            for (what, p) in [("start", start.position()), ("goal", goal)] {
                if !inside(p) {
                    return Err(SimError::NoPath(format!(
                        "{}: {what} {i} ({:.2}, {:.2}) lies outside the map, which spans x \
                         {:.2}..{:.2} and y {:.2}..{:.2} m",
                        world.name, p.x, p.y, world.min.x, world.max.x, world.min.y, world.max.y
                    )));
                }
            }
            if !world.is_free(start.position(), cfg.robot.limits.radius) {
                return Err(SimError::NoPath(format!(
                    "{}: start {} ({:.2}, {:.2}) is inside an obstacle or off the map",
                    world.name, i, start.x, start.y
                )));
            }
            let path = g.shortest_path(start.position(), goal).ok_or_else(|| {
                SimError::NoPath(format!(
                    "{}: no collision-free path from start ({:.2}, {:.2}) to goal ({:.2}, {:.2}) (pair {i})",
                    world.name, start.x, start.y, goal.x, goal.y
                ))
            })?;
            Ok(StartGoal { start, goal, shortest_path_m: polyline_length(&path) })
        })
        .collect()
}
