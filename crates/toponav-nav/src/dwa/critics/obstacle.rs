//! Clearance critic: Fox et al.'s `dist` term plus the hard collision check.

use crate::dwa::clearance_field::ClearanceField;
use crate::dwa::critic::{Critic, DwaContext};
use crate::dwa::point_grid::PointGrid;
use crate::dwa::trajectory::Trajectory;
use toponav_core::Vec2;

/// Bucket edge of the obstacle index, metres.
const GRID_CELL: f64 = 0.25;
/// Tolerance of the "no closer than now" comparisons, metres.
const ESCAPE_EPS: f64 = 1e-9;
/// Inside the margin, the fraction of the distance to the nearer edge of the
/// margin band (`robot_radius` or the reject distance) by which an escape
/// trajectory may dip below the current clearance.
const ESCAPE_DIP: f64 = 0.25;

/// Rejects trajectories that bring the circular footprint too close to an
/// obstacle point and costs the others by their lack of clearance.
///
/// With `d` the smallest distance from any pose of the trajectory to any
/// obstacle point, `d_end` that of its last pose, `d0` that of the current
/// pose, `r = robot_radius` and `R = robot_radius + safety_margin` (the
/// reject distance):
///
/// * outside the margin (`d0 >= R`) a trajectory is rejected iff `d < R`,
///   exactly (whatever the field's bounds say, a trajectory whose exact
///   clearance stays `>= R` is never rejected);
/// * inside the margin (`d0 < R`, pushed there by noise or by ramping to a
///   command) a trajectory is valid iff it ends no closer than now
///   (`d_end >= d0`) and never dips below `d0` by more than
///   `ESCAPE_DIP · min(d0 - r, R - d0)`: a quarter of the distance to the
///   nearer edge of the margin band, so the allowance vanishes at both edges
///   (continuous with the rule outside, none at all once touching) and even
///   a string of such dips only approaches `r` geometrically. Moving away,
///   sliding along, stopping and turning in place are always allowed, and so
///   is driving past an obstacle that is a hair ahead of abeam: with the
///   strict "never closer than now" rule that forward motion was rejected
///   while the heading critics held the robot short of the exact abeam
///   heading, and a robot inside its margin never left;
/// * the cost is `1 - clamp(d - r, 0, clearance_cap) / clearance_cap`, in
///   `[0, 1]`, decreasing with clearance and flat beyond `clearance_cap`.
///
/// Speed: a [`ClearanceField`] gives an `O(1)` lower bound and estimate of
/// the clearance of every pose; only poses whose lower bound falls below
/// `R` get an exact nearest-point query on a bucket grid, so every decision
/// (rejection, escape) is exact while the (soft) cost uses the field's
/// estimate (within `field_resolution · √2`) away from obstacles.
///
/// Because the rollout lasts `sim_time >= v_max / (2 acc_v)`, a
/// collision-free rollout also contains the braking distance, which is Fox
/// et al.'s admissibility condition `v <= sqrt(2 dist(v, w) acc_v)`.
#[derive(Debug, Clone)]
pub struct ObstacleCritic {
    weight: f64,
    grid: PointGrid,
    field: ClearanceField,
    /// Distance from the current pose to the nearest obstacle, metres
    /// (infinite when none is within the query radius).
    current_distance: f64,
    /// No pose of a valid trajectory is closer than this, metres.
    floor: f64,
    reject_distance: f64,
    robot_radius: f64,
    clearance_cap: f64,
    query_radius: f64,
}

impl ObstacleCritic {
    /// A critic with the given weight; geometry comes from the context's
    /// config in [`prepare`](Critic::prepare).
    pub fn new(weight: f64) -> Self {
        Self {
            weight,
            grid: PointGrid::new(),
            field: ClearanceField::new(),
            current_distance: f64::INFINITY,
            floor: 0.0,
            reject_distance: 0.0,
            robot_radius: 0.0,
            clearance_cap: 1.0,
            query_radius: 0.0,
        }
    }

    /// Distance from the robot centre to the nearest obstacle point found in
    /// the last `prepare`, metres (infinite if none within reach).
    pub fn current_distance(&self) -> f64 {
        self.current_distance
    }

    /// Smallest centre-to-obstacle distance a valid trajectory may have in
    /// this cycle, metres: the reject distance outside the margin, the
    /// current clearance less the allowed dip inside it.
    pub fn floor(&self) -> f64 {
        self.floor
    }

    /// Number of obstacle points indexed in the last `prepare` (those close
    /// enough to matter for any trajectory).
    pub fn indexed_points(&self) -> usize {
        self.grid.len()
    }

    /// The clearance of `p`, metres: exact below `reject_distance`, the
    /// field's estimate (or a value `>= reject_distance`) above.
    #[inline]
    fn distance(&self, p: Vec2) -> f64 {
        match self.field.centre_distance(p) {
            Some(c) if c - self.field.slack() >= self.reject_distance => c,
            Some(c) => match self.grid.nearest_within(p, self.reject_distance) {
                Some(exact) => exact,
                None => c.max(self.reject_distance),
            },
            None => self
                .grid
                .nearest_within(p, self.query_radius)
                .unwrap_or(f64::INFINITY),
        }
    }

    /// Smallest centre-to-obstacle distance along `traj`, metres (exact
    /// below `reject_distance`, the field's estimate above), or `None` when
    /// the trajectory is rejected (see the type's docs).
    fn min_distance(&self, traj: &Trajectory<'_>) -> Option<f64> {
        let mut d_min = f64::INFINITY;
        let mut d_end = f64::INFINITY;
        for pose in traj.poses {
            d_end = self.distance(pose.position());
            if d_end < d_min {
                d_min = d_end;
                if d_min < self.floor {
                    return None;
                }
            }
        }
        // Inside the margin, a trajectory that gets closer than now must end
        // no closer than now.
        let d0 = self.current_distance - ESCAPE_EPS;
        if self.current_distance < self.reject_distance && d_min < d0 && d_end < d0 {
            return None;
        }
        Some(d_min)
    }
}

impl Critic for ObstacleCritic {
    fn name(&self) -> &str {
        "obstacle"
    }

    fn prepare(&mut self, ctx: &DwaContext<'_>) {
        let c = ctx.config;
        self.robot_radius = c.limits.radius;
        self.reject_distance = c.reject_distance();
        self.clearance_cap = c.clearance_cap;
        self.query_radius = c.limits.radius + c.clearance_cap.max(c.safety_margin);
        // Only points within the query radius of the rollouts' bounding box
        // can matter.
        let (lo, hi) = ctx.pose_bounds;
        let far_corner = Vec2::new(lo.x.abs().max(hi.x.abs()), lo.y.abs().max(hi.y.abs()));
        let keep = far_corner.norm() + self.query_radius + 1e-6;
        self.grid
            .rebuild(ctx.obstacles, Vec2::default(), keep, GRID_CELL);
        let res = c.field_resolution;
        let band = self.query_radius + res * std::f64::consts::SQRT_2;
        self.field.rebuild(ctx.obstacles, lo, hi, res, band);
        self.current_distance = self
            .grid
            .nearest_within(Vec2::default(), self.query_radius)
            .unwrap_or(f64::INFINITY);
        let (d0, r, big_r) = (
            self.current_distance,
            self.robot_radius,
            self.reject_distance,
        );
        self.floor = if d0 >= big_r {
            big_r
        } else {
            d0 - ESCAPE_DIP * (d0 - r).min(big_r - d0).max(0.0)
        };
    }

    fn score(&self, traj: &Trajectory<'_>, _ctx: &DwaContext<'_>) -> Option<f64> {
        if self.grid.is_empty() {
            // Nothing within reach of any rollout.
            return Some(0.0);
        }
        let d = self.min_distance(traj)?;
        let gap = (d - self.robot_radius).clamp(0.0, self.clearance_cap);
        Some(1.0 - gap / self.clearance_cap)
    }

    fn weight(&self) -> f64 {
        self.weight
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dwa::config::DwaConfig;
    use crate::dwa::trajectory::arc_pose;
    use toponav_core::{Pose2, Twist};

    fn rollout(v: f64, w: f64) -> Vec<Pose2> {
        (1..=15).map(|k| arc_pose(v, w, 0.1 * k as f64)).collect()
    }

    fn wall_at_x(x: f64) -> Vec<Vec2> {
        (-40..=40).map(|i| Vec2::new(x, i as f64 * 0.025)).collect()
    }

    fn prepared(obstacles: &[Vec2], config: &DwaConfig) -> ObstacleCritic {
        let ctx = DwaContext::new(obstacles, Vec2::new(5.0, 0.0), Twist::ZERO, config);
        let mut c = ObstacleCritic::new(1.0);
        c.prepare(&ctx);
        c
    }

    fn score(
        c: &ObstacleCritic,
        poses: &[Pose2],
        obstacles: &[Vec2],
        config: &DwaConfig,
    ) -> Option<f64> {
        let ctx = DwaContext::new(obstacles, Vec2::new(5.0, 0.0), Twist::ZERO, config);
        c.score(&Trajectory::new(Twist::ZERO, poses, 0.1), &ctx)
    }

    #[test]
    fn rejects_trajectory_into_wall_and_accepts_turning_away() {
        let cfg = DwaConfig::default();
        let wall = wall_at_x(1.2);
        let c = prepared(&wall, &cfg);
        // The wall is beyond the query radius (0.3 + 0.5) of the current pose.
        assert!(c.current_distance().is_infinite());
        // Straight at 1 m/s reaches x = 1.5: through the wall.
        assert_eq!(score(&c, &rollout(1.0, 0.0), &wall, &cfg), None);
        // Slow enough to stay 0.35 m short: x_end = 0.75, d = 0.45, valid.
        let slow = score(&c, &rollout(0.5, 0.0), &wall, &cfg).expect("valid");
        assert!(slow > 0.0 && slow < 1.0);
        // Standing still: far from the wall, cost 0 (gap 0.9 >= cap 0.5).
        assert_eq!(score(&c, &rollout(0.0, 0.0), &wall, &cfg), Some(0.0));
    }

    #[test]
    fn cost_decreases_with_clearance_and_saturates() {
        let cfg = DwaConfig::default();
        let costs: Vec<f64> = [0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
            .iter()
            .map(|&y| {
                let obs = [Vec2::new(0.8, y)];
                let c = prepared(&obs, &cfg);
                score(&c, &rollout(1.0, 0.0), &obs, &cfg).expect("valid")
            })
            .collect();
        for w in costs.windows(2) {
            assert!(w[1] <= w[0]);
        }
        assert!(costs[0] > costs[2]);
        // Gap 0.4 -> cost 1 - 0.4 / 0.5 = 0.2.
        assert!((costs[3] - 0.2).abs() < 1e-9);
        assert_eq!(costs[5], 0.0);
    }

    #[test]
    fn margin_zone_rejects_unless_escaping() {
        let cfg = DwaConfig::default();
        // Obstacle 0.33 m to the left: inside robot_radius + margin = 0.35.
        let obs = [Vec2::new(0.0, 0.33)];
        let c = prepared(&obs, &cfg);
        assert!((c.current_distance() - 0.33).abs() < 1e-12);
        // Dip allowance: a quarter of min(0.33 - 0.3, 0.35 - 0.33) = 5 mm.
        assert!((c.floor() - 0.325).abs() < 1e-12);
        // Turning towards it gets closer: rejected.
        assert_eq!(score(&c, &rollout(0.3, 1.0), &obs, &cfg), None);
        // Standing still or rotating in place: allowed, costed by the
        // current clearance (gap 0.03 of the 0.5 cap).
        let still = score(&c, &rollout(0.0, 0.0), &obs, &cfg).expect("valid");
        assert!((still - 0.94).abs() < 1e-9, "{still}");
        assert_eq!(score(&c, &rollout(0.0, 2.0), &obs, &cfg), Some(still));
        // Turning away: allowed, and cheaper than staying.
        let away = score(&c, &rollout(0.3, -1.0), &obs, &cfg).expect("valid");
        assert!(away < still, "{away} vs {still}");
    }

    #[test]
    fn inside_the_margin_passing_an_obstacle_just_ahead_of_abeam_is_allowed() {
        let cfg = DwaConfig::default();
        // 0.34 m to the right, 5 mm ahead of abeam: driving straight on first
        // gets 0.04 mm closer, then leaves. The strict "never closer than
        // now" rule rejected it (and so every forward trajectory).
        let obs = [Vec2::new(0.005, -0.34)];
        let c = prepared(&obs, &cfg);
        let d0 = c.current_distance();
        assert!(d0 < cfg.reject_distance());
        for v in [0.05, 0.3, 1.0] {
            let cost = score(&c, &rollout(v, 0.0), &obs, &cfg);
            assert!(cost.is_some(), "v = {v} rejected");
        }
        // Veering right, into it: rejected.
        assert_eq!(score(&c, &rollout(0.3, -1.0), &obs, &cfg), None);
    }

    #[test]
    fn inside_the_margin_dips_are_bounded_and_must_end_farther() {
        let cfg = DwaConfig::default();
        // 0.335 m to the right, 2 cm ahead: d0 = 0.3356, allowance
        // 0.25 * min(0.0356, 0.0144) = 3.6 mm, floor 0.3320.
        let obs = [Vec2::new(0.02, -0.335)];
        let c = prepared(&obs, &cfg);
        let d0 = c.current_distance();
        assert!((c.floor() - (d0 - 0.25 * (0.35 - d0))).abs() < 1e-12);
        // Passing it (closest 0.335) and ending farther than now: valid.
        assert!(score(&c, &rollout(0.1, 0.0), &obs, &cfg).is_some());
        // Stopping abeam of it (closest 0.335 at the end): ends closer, rejected.
        assert_eq!(score(&c, &rollout(0.02 / 1.5, 0.0), &obs, &cfg), None);
        // Passing closer than the floor: rejected even though it ends farther.
        let obs = [Vec2::new(0.1, -0.32)];
        let c = prepared(&obs, &cfg);
        assert!(c.floor() > 0.32);
        assert_eq!(score(&c, &rollout(0.3, 0.0), &obs, &cfg), None);
        // Touching: no dip at all, only trajectories that never get closer.
        let obs = [Vec2::new(0.05, -0.29)];
        let c = prepared(&obs, &cfg);
        assert_eq!(c.floor(), c.current_distance());
        assert_eq!(score(&c, &rollout(0.3, 0.0), &obs, &cfg), None);
        assert!(score(&c, &rollout(0.0, 0.5), &obs, &cfg).is_some());
    }

    #[test]
    fn outside_the_margin_the_floor_is_the_reject_distance() {
        let cfg = DwaConfig::default();
        let obs = [Vec2::new(0.05, -0.36)];
        let c = prepared(&obs, &cfg);
        assert_eq!(c.floor(), cfg.reject_distance());
        // Passing at 0.36 and ending closer than now is fine out here.
        assert!(score(&c, &rollout(0.05 / 1.5, 0.0), &obs, &cfg).is_some());
        // Passing at 0.345 is not.
        let obs = [Vec2::new(0.3, -0.345)];
        let c = prepared(&obs, &cfg);
        assert!(c.current_distance() > cfg.reject_distance());
        assert_eq!(score(&c, &rollout(0.3, 0.0), &obs, &cfg), None);
    }

    #[test]
    fn ignores_non_finite_and_far_points() {
        let cfg = DwaConfig::default();
        let obs = [
            Vec2::new(f64::NAN, 0.0),
            Vec2::new(f64::INFINITY, 0.0),
            Vec2::new(30.0, 0.0),
        ];
        let c = prepared(&obs, &cfg);
        assert_eq!(c.indexed_points(), 0);
        assert_eq!(score(&c, &rollout(1.0, 0.0), &obs, &cfg), Some(0.0));
    }
}
