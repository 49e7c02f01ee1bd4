//! Speed critic: Fox et al.'s `velocity` term with a goal slow-down.

use crate::dwa::critic::{Critic, DwaContext};
use crate::dwa::trajectory::Trajectory;

/// Costs a trajectory by how far its linear velocity is from the target
/// speed `v* = min(v_max, sqrt(2 acc_v d_goal))`, m/s.
///
/// Far from the goal `v* = v_max` and the cost `v_max - v` prefers fast
/// forward motion, as Fox et al.'s `velocity(v, w)` term. Within braking
/// distance of the goal `v*` is the fastest speed from which the robot can
/// still stop at the goal, so the robot slows down instead of overshooting.
/// Reversing (`v < 0`, only if `v_min < 0`) always costs more than stopping.
#[derive(Debug, Clone)]
pub struct SpeedCritic {
    weight: f64,
    target: f64,
}

impl SpeedCritic {
    /// A critic with the given weight.
    pub fn new(weight: f64) -> Self {
        Self {
            weight,
            target: 0.0,
        }
    }

    /// Target speed of the last `prepare`, m/s.
    pub fn target_speed(&self) -> f64 {
        self.target
    }
}

impl Critic for SpeedCritic {
    fn name(&self) -> &str {
        "speed"
    }

    fn prepare(&mut self, ctx: &DwaContext<'_>) {
        let c = ctx.config;
        let d = ctx.goal.norm();
        self.target = if d.is_finite() {
            c.limits
                .v_max
                .min((2.0 * c.limits.acc_v * d).sqrt())
                .max(0.0)
        } else {
            c.limits.v_max
        };
    }

    fn score(&self, traj: &Trajectory<'_>, _ctx: &DwaContext<'_>) -> Option<f64> {
        Some((traj.twist.v - self.target).abs())
    }

    fn weight(&self) -> f64 {
        self.weight
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dwa::config::DwaConfig;
    use toponav_core::{Twist, Vec2};

    fn costs(goal: Vec2, speeds: &[f64]) -> (f64, Vec<f64>) {
        let cfg = DwaConfig::default();
        let ctx = DwaContext::new(&[], goal, Twist::ZERO, &cfg);
        let mut c = SpeedCritic::new(1.0);
        c.prepare(&ctx);
        let out = speeds
            .iter()
            .map(|&v| {
                c.score(&Trajectory::new(Twist::new(v, 0.3), &[], 0.1), &ctx)
                    .unwrap()
            })
            .collect();
        (c.target_speed(), out)
    }

    #[test]
    fn prefers_fast_far_from_goal() {
        let (target, c) = costs(Vec2::new(10.0, 0.0), &[0.0, 0.5, 1.0, -0.2]);
        assert_eq!(target, 1.0);
        assert!(c[2] < c[1] && c[1] < c[0] && c[0] < c[3]);
        assert_eq!(c[2], 0.0);
    }

    #[test]
    fn slows_down_within_braking_distance() {
        // d = 0.125 m, acc 1 m/s^2: v* = sqrt(0.25) = 0.5 m/s.
        let (target, c) = costs(Vec2::new(0.0, 0.125), &[0.2, 0.5, 0.9]);
        assert!((target - 0.5).abs() < 1e-12);
        assert!(c[1] < c[0] && c[1] < c[2]);
    }
}
