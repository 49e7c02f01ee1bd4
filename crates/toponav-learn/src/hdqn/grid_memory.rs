//! The metric memory of the `toponav-grid` variant ([`GridMemory`]), a
//! deviation from the paper (`hdqn.grid`).
//!
//! The paper's topological map keeps landmarks, subgoals and the edges
//! between them, but no geometry of where the robot cannot pass: a
//! barrier wall between the robot and the goal is forgotten as soon as it
//! leaves the scan, and Euclidean goal-directedness keeps pointing into
//! it. This variant also keeps the `frontier` baseline's log-odds
//! occupancy grid (odom frame, from the LiDAR and the elevation patch) and
//! the optimistic distance to the goal through it
//! ([`toponav_nav::frontier::GoalField`]: unknown space free). That
//! distance `D` then
//! - replaces the straight line in every candidate's goal-directedness,
//!   `GD(l) = (D(p) - D(l)) / R(l)` clamped to `[-1, 1]`, `R(l)` the
//!   distance from the robot to `l` through the grid (the share of the way
//!   to `l` that shortens the way to go; about the cosine of the paper's
//!   `GD` where nothing is in the way); the goal's own slot gets 1 while
//!   the straight line to it crosses nothing known, else at most 0.5
//!   ([`GridMemory::goal_straightness`]), and Algorithm 1 heads for the
//!   goal only while that is at least [`super::rules::GOAL_STRAIGHT_MIN`];
//! - is the distance to go in the task reward's potential `Phi`;
//! - gives one more candidate source, the farthest point of the grid's
//!   path toward the goal (steepest descent of `D`, at most
//!   [`GRID_PATH_LOOKAHEAD_M`] long) that the scan sees. It is a new point at each decision,
//!   so its novelty counts no visits.
//!
//! The field is recomputed every `GRID_FIELD_PERIOD_S` seconds of episode
//! time (a snapshot in between), which keeps its cost at a few per cent of
//! a control step.

use super::openings::line_of_sight;
use toponav_core::{Observation, Pose2, Vec2};
use toponav_nav::frontier::{FrontierConfig, GoalField, GridFeed, OccupancyGrid};

/// Coarse cell of the goal field, metres. Ours: 0.4 m (two grid cells;
/// the terrain scenario's narrowest passage, 1 m, keeps a free cell).
pub const GRID_FIELD_CELL_M: f64 = 0.2;
/// How often the goal field is recomputed, seconds of episode time. Ours.
pub const GRID_FIELD_PERIOD_S: f64 = 1.0;
/// The grid path's candidate is at most this far along the path, metres.
/// Ours: 3 m, a carrot the DWA can follow through a passage (the
/// `frontier` baseline's lookahead is 2 m).
pub const GRID_PATH_LOOKAHEAD_M: f64 = 3.0;
/// The grid path's candidate is at least this far from the robot, metres.
const MIN_PATH_POINT_M: f64 = 1.0;

/// The occupancy grid and its goal field (see the module documentation).
#[derive(Debug, Clone)]
pub struct GridMemory {
    grid: OccupancyGrid,
    feed: GridFeed,
    field: GoalField,
    /// Distances from the robot at the last decision ([`Self::prepare`]).
    from_robot: GoalField,
    goal: Vec2,
    /// Episode time of the last field computation, seconds.
    computed_s: Option<f64>,
}

impl GridMemory {
    /// An empty memory for an episode toward `goal` (odom frame).
    pub fn new(goal: Vec2) -> Self {
        Self {
            grid: OccupancyGrid::new(&FrontierConfig::default()),
            feed: GridFeed::default(),
            field: GoalField::new(GRID_FIELD_CELL_M),
            from_robot: GoalField::new(GRID_FIELD_CELL_M),
            goal,
            computed_s: None,
        }
    }

    /// Integrates the new sensor messages of `obs` (taken at `pose`) and
    /// recomputes the field when it is due at episode time `t` seconds.
    pub fn observe(&mut self, pose: Pose2, obs: &Observation, t: f64) {
        self.feed.integrate(&mut self.grid, pose, obs);
        // Due when never computed, after the period, or when time went back.
        if !self
            .computed_s
            .is_some_and(|s| t >= s && t - s < GRID_FIELD_PERIOD_S)
        {
            self.field.compute(&self.grid, self.goal);
            self.computed_s = Some(t);
        }
    }

    /// The distance to go from `p`, metres: through the grid, or the
    /// straight line where the field says nothing (outside it, or the goal
    /// walled off by what the robot has seen, which only a wrong map does).
    pub fn distance_to_go(&self, p: Vec2) -> f64 {
        self.field.distance(p).unwrap_or_else(|| p.dist(self.goal))
    }

    /// Computes the distances from the robot at `p` for a decision's
    /// goal-directedness (a meta decision; not every control step).
    pub fn prepare(&mut self, p: Vec2) {
        self.from_robot.compute(&self.grid, p);
    }

    /// `GD(l)` through the grid for a robot at `p` (see the module
    /// documentation), after [`Self::prepare`] at `p`: 0 for `l` at `p`,
    /// -1 for a point the grid says cannot be reached.
    pub fn goal_directedness(&self, p: Vec2, l: Vec2) -> f64 {
        let Some(r) = self.from_robot.distance(l) else {
            return -1.0;
        };
        if r.is_nan() || r <= 1e-6 {
            return 0.0;
        }
        ((self.distance_to_go(p) - self.distance_to_go(l)) / r).clamp(-1.0, 1.0)
    }

    /// The goal's own goal-directedness in this variant: 1 while the
    /// straight line from `p` to the goal crosses nothing the grid knows
    /// as blocked, else half the straightness `|p - g| / D(p)` (so at most
    /// 0.5: a seen wall stands in the way).
    pub fn goal_straightness(&self, p: Vec2) -> f64 {
        if self.field.segment_clear(p, self.goal) {
            return 1.0;
        }
        let d = self.distance_to_go(p);
        if d > 1e-6 {
            0.5 * (p.dist(self.goal) / d).clamp(0.0, 1.0)
        } else {
            0.5
        }
    }

    /// The farthest point of the grid's path toward the goal, at most
    /// [`GRID_PATH_LOOKAHEAD_M`] (and `reach_m`) metres of path from
    /// `pose`, that `obs`'s scan sees; `None` when there is none at least a
    /// metre away.
    pub fn path_point(&self, obs: &Observation, pose: Pose2, reach_m: f64) -> Option<Vec2> {
        let p = pose.position();
        self.field
            .descent(p, reach_m.min(GRID_PATH_LOOKAHEAD_M))
            .into_iter()
            .take_while(|&q| line_of_sight(&obs.scan, pose, q))
            .last()
            .filter(|q| q.dist(p) >= MIN_PATH_POINT_M)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use toponav_core::LaserScan;

    /// A full scan from the origin with a wall along y = 3 for x < 4
    /// (returns where the beams meet it), nothing elsewhere.
    fn wall_scan() -> LaserScan {
        super::super::openings::full_scan(720, |a| {
            let (c, s) = (a.cos(), a.sin());
            if s > 1e-6 {
                let r = 3.0 / s;
                if r * c < 4.0 && r < 9.0 {
                    return r as f32;
                }
            }
            f32::INFINITY
        })
    }

    #[test]
    fn the_grid_turns_goal_directedness_away_from_a_seen_wall() {
        let obs = Observation {
            scan: wall_scan(),
            ..Default::default()
        };
        let goal = Vec2::new(0.0, 6.0);
        let mut m = GridMemory::new(goal);
        m.observe(Pose2::default(), &obs, 0.0);
        let p = Vec2::default();
        // Straight toward the goal runs into the wall: the way round
        // through its end at x = 4 is longer than the straight line.
        assert!(m.distance_to_go(p) > 7.0, "{}", m.distance_to_go(p));
        assert!(m.goal_straightness(p) <= 0.5);
        assert_eq!(m.goal_straightness(Vec2::new(6.0, 5.0)), 1.0);
        m.prepare(p);
        let into_wall = m.goal_directedness(p, Vec2::new(0.0, 2.5));
        let to_end = m.goal_directedness(p, Vec2::new(4.5, 2.5));
        assert!(to_end > into_wall, "{to_end} vs {into_wall}");
        assert!(into_wall < 0.5);
        let q = m.path_point(&obs, Pose2::default(), 10.0).unwrap();
        assert!(q.x > 2.0, "the path goes round the wall's end: {q:?}");
        assert_eq!(m.goal_directedness(p, p), 0.0);
        // Not due again within the period; due after it.
        m.observe(Pose2::default(), &obs, 0.5);
        assert_eq!(m.computed_s, Some(0.0));
        m.observe(Pose2::default(), &obs, 1.0);
        assert_eq!(m.computed_s, Some(1.0));
    }
}
