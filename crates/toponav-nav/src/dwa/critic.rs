//! The critic seam: small scoring functions, one per concern, as in Nav2 DWB.

use super::config::DwaConfig;
use super::trajectory::Trajectory;
use toponav_core::{Twist, Vec2};

/// What every critic may look at during one planning cycle.
///
/// Everything is in the robot frame at planning time (x forward, y left):
/// the robot is at the origin facing +x.
#[derive(Debug, Clone, Copy)]
pub struct DwaContext<'a> {
    /// Obstacle points, metres, robot frame (scan returns, non-traversable
    /// elevation cells, ...). May contain non-finite values, which critics
    /// ignore.
    pub obstacles: &'a [Vec2],
    /// Goal position, metres, robot frame.
    pub goal: Vec2,
    /// Current (measured) velocity, robot frame.
    pub current: Twist,
    /// The planner's configuration.
    pub config: &'a DwaConfig,
    /// Axis-aligned box holding the origin and every pose of every rollout
    /// of this cycle, `(min corner, max corner)`, metres, robot frame.
    pub pose_bounds: (Vec2, Vec2),
}

impl<'a> DwaContext<'a> {
    /// A context whose `pose_bounds` is the square that any rollout of
    /// `config` stays in (`± max(|v_max|, |v_min|) · sim_time`); the planner
    /// narrows it to the actual rollouts.
    pub fn new(obstacles: &'a [Vec2], goal: Vec2, current: Twist, config: &'a DwaConfig) -> Self {
        let r = config.limits.v_max.abs().max(config.limits.v_min().abs()) * config.sim_time;
        Self {
            obstacles,
            goal,
            current,
            config,
            pose_bounds: (Vec2::new(-r, -r), Vec2::new(r, r)),
        }
    }
}

/// Scores trajectories; lower cost is better.
///
/// The planner calls [`prepare`](Critic::prepare) once per cycle, then
/// [`score`](Critic::score) for every trajectory not yet rejected. Each
/// critic's costs are normalised over the valid samples
/// ([`Normalization`](super::config::Normalization)), multiplied by
/// [`weight`](Critic::weight) and summed; the lowest total wins.
pub trait Critic: Send {
    /// Short name, for logs and debugging (for example `"obstacle"`).
    fn name(&self) -> &str;
    /// Builds per-cycle state (indices, targets). Default: nothing.
    fn prepare(&mut self, _ctx: &DwaContext<'_>) {}
    /// Raw cost of `traj` (finite, lower is better), or `None` to reject it.
    /// A non-finite cost is treated as a rejection.
    fn score(&self, traj: &Trajectory<'_>, ctx: &DwaContext<'_>) -> Option<f64>;
    /// Weight of this critic's normalised cost (dimensionless, >= 0).
    fn weight(&self) -> f64;
}
