//! Configuration of the Dynamic Window Approach planner.
//!
//! Kinematic limits default to a Clearpath-Jackal-like differential-drive
//! robot (about 1 m/s, 2 rad/s). Sampling resolution follows Nav2 DWB's
//! `XYTheta` iterator (`vx_samples = 20`, `vtheta_samples = 20`); the horizon
//! is a little shorter than DWB's `sim_time = 1.7 s`. The objective has the
//! three terms of Fox, Burgard and Thrun (1997), "The Dynamic Window Approach
//! to Collision Avoidance" — `heading`, `dist` (clearance) and `velocity` —
//! plus Nav2 DWB's goal-distance critic and our free-space critic, each
//! normalised over the sample set before weighting (Fox et al. normalise
//! their three terms to `[0, 1]` before the weighted sum).

use crate::error::{non_negative, positive, NavError};
use serde::{Deserialize, Serialize};
use toponav_core::RobotLimits;

/// How each critic's raw costs are normalised over the valid samples before
/// they are weighted and summed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalization {
    /// `(c - min) / (max - min)`, so every critic spans `[0, 1]` over the
    /// valid samples (all zero when they are equal): one way to bring each
    /// term to `[0, 1]` as Fox et al. do before weighting.
    #[default]
    MinMax,
    /// `c / sum(c)` over the valid samples (costs must be non-negative).
    Sum,
    /// Raw costs, as Nav2 DWB does (weights then carry the units).
    None,
}

/// Weights of the default critics (dimensionless; they multiply normalised
/// costs, so only their ratios matter under [`Normalization::MinMax`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CriticWeights {
    /// Goal-heading critic (Fox et al.'s `heading` term): angle between the
    /// trajectory's final heading and the direction to the goal.
    pub goal_heading: f64,
    /// Goal-distance critic (Nav2 DWB `GoalDist`): closest approach of the
    /// trajectory to the goal.
    pub goal_distance: f64,
    /// Obstacle critic (Fox et al.'s `dist` term): lack of clearance.
    pub obstacle: f64,
    /// Speed critic (Fox et al.'s `velocity` term): shortfall from the
    /// fastest forward speed that can still stop at the goal.
    pub speed: f64,
    /// Free-space critic: lack of room straight ahead of the trajectory's
    /// end (our addition; breaks the stall in front of an obstacle).
    pub free_space: f64,
}

impl Default for CriticWeights {
    /// Ours, not Fox et al.'s. Chosen by a sweep of the closed-loop runs in
    /// `tests/corridor.rs` (straight, skewed-start and both L-turn
    /// corridors) plus 60 random fields of square posts: every corridor run
    /// succeeds and 55 of the 60 post fields are crossed, the best of the
    /// grid. Goal distance dominates heading: with heading dominant the
    /// robot turns towards a goal behind the inner wall of an L-turn and
    /// stalls facing that wall.
    fn default() -> Self {
        Self {
            goal_heading: 0.3,
            goal_distance: 1.0,
            obstacle: 0.4,
            speed: 0.8,
            free_space: 1.0,
        }
    }
}

/// Parameters of the Dynamic Window Approach planner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DwaConfig {
    /// The robot's radius, speed, acceleration limits and control period,
    /// robot frame ([`RobotLimits`]: the dynamic window is what they make
    /// reachable within one control period). Not read from `[dwa]`: the
    /// harness, the ROS 2 node and the Python binding fill them from
    /// `[sim.robot]`, so that the planner never plans with limits the robot
    /// does not have (`[dwa] v_max = ...` is refused as an unknown key).
    /// Standalone: [`DwaConfig::for_robot`].
    #[serde(skip)]
    pub limits: RobotLimits,
    /// Linear-velocity samples across the dynamic window (Nav2 DWB default 20).
    pub vx_samples: usize,
    /// Angular-velocity samples across the dynamic window (Nav2 DWB
    /// `vtheta_samples` default 20).
    pub w_samples: usize,
    /// Forward-simulation horizon of each trajectory, seconds (DWB uses 1.7).
    /// Must be at least `v_max / (2 acc_v)` so that a collision-free rollout
    /// also proves the robot can brake in time (Fox et al.'s admissible
    /// velocities).
    pub sim_time: f64,
    /// Time between consecutive poses of a rollout, seconds (DWB
    /// `time_granularity`-style; the step is shrunk so it divides `sim_time`).
    pub sim_granularity: f64,
    /// Extra clearance demanded on top of `robot_radius`, metres.
    pub safety_margin: f64,
    /// Gap between footprint and obstacle beyond which the obstacle critic
    /// no longer cares, metres (its cost saturates there).
    pub clearance_cap: f64,
    /// Cell edge of the obstacle critic's clearance field, metres. Poses
    /// whose field lower bound is within the safety threshold get an exact
    /// check, so this trades speed for fewer exact checks, not safety.
    pub field_resolution: f64,
    /// How far ahead of a trajectory's end the free-space critic looks for
    /// room to keep driving, metres.
    pub free_space_lookahead: f64,
    /// Angular speed of the rotate-in-place recovery used when every
    /// trajectory is rejected, and of the planner's stall breaker (a robot
    /// at rest whose best choice is to stay put turns in place instead),
    /// rad/s (clamped to the dynamic window).
    pub recovery_w: f64,
    /// Weights of the default critics.
    pub weights: CriticWeights,
    /// How critic costs are normalised over the sample set.
    pub normalization: Normalization,
}

impl Default for DwaConfig {
    fn default() -> Self {
        Self {
            limits: RobotLimits::default(),
            vx_samples: 20,
            w_samples: 20,
            sim_time: 1.5,
            sim_granularity: 0.1,
            safety_margin: 0.05,
            clearance_cap: 0.5,
            field_resolution: 0.05,
            free_space_lookahead: 3.0,
            recovery_w: 1.0,
            weights: CriticWeights::default(),
            normalization: Normalization::MinMax,
        }
    }
}

impl DwaConfig {
    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<(), NavError> {
        let l = &self.limits;
        non_negative("limits.radius", l.radius)?;
        positive("limits.v_max", l.v_max)?;
        non_negative("limits.v_reverse_max", l.v_reverse_max)?;
        positive("limits.w_max", l.w_max)?;
        positive("limits.acc_v", l.acc_v)?;
        positive("limits.acc_w", l.acc_w)?;
        positive("limits.dt", l.dt)?;
        if self.vx_samples == 0 {
            return Err(NavError::config("vx_samples", "must be >= 1"));
        }
        if self.w_samples == 0 {
            return Err(NavError::config("w_samples", "must be >= 1"));
        }
        positive("sim_time", self.sim_time)?;
        positive("sim_granularity", self.sim_granularity)?;
        if self.sim_time / self.sim_granularity > 10_000.0 {
            return Err(NavError::config(
                "sim_granularity",
                "more than 10000 poses per trajectory",
            ));
        }
        let braking = l.v_max.max(-l.v_min()) / (2.0 * l.acc_v);
        if self.sim_time + 1e-12 < braking {
            return Err(NavError::config(
                "sim_time",
                format!(
                    "must be >= max(|v|) / (2 acc_v) = {braking} s so a collision-free rollout \
                     implies the robot can stop in time"
                ),
            ));
        }
        non_negative("safety_margin", self.safety_margin)?;
        positive("clearance_cap", self.clearance_cap)?;
        positive("free_space_lookahead", self.free_space_lookahead)?;
        positive("field_resolution", self.field_resolution)?;
        if self.field_resolution > 1.0 {
            return Err(NavError::config("field_resolution", "must be <= 1 m"));
        }
        non_negative("recovery_w", self.recovery_w)?;
        let w = &self.weights;
        non_negative("weights.goal_heading", w.goal_heading)?;
        non_negative("weights.goal_distance", w.goal_distance)?;
        non_negative("weights.obstacle", w.obstacle)?;
        non_negative("weights.speed", w.speed)?;
        non_negative("weights.free_space", w.free_space)?;
        Ok(())
    }

    /// Distance from the robot centre below which an obstacle point rejects
    /// a trajectory, metres (`limits.radius + safety_margin`).
    #[inline]
    pub fn reject_distance(&self) -> f64 {
        self.limits.radius + self.safety_margin
    }

    /// The default planner for a robot with these limits.
    pub fn for_robot(limits: RobotLimits) -> Self {
        Self {
            limits,
            ..Self::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::testing::{assert_serde_round_trip, bad_field};

    #[test]
    fn defaults_are_valid() {
        DwaConfig::default().validate().unwrap();
    }

    #[test]
    fn validate_names_the_bad_field() {
        let c = DwaConfig::for_robot(RobotLimits {
            v_reverse_max: -2.0,
            ..RobotLimits::default()
        });
        assert_eq!(bad_field(c.validate()), "limits.v_reverse_max");
        let c = DwaConfig {
            sim_time: 0.2,
            ..DwaConfig::default()
        };
        assert_eq!(bad_field(c.validate()), "sim_time");
        let c = DwaConfig::for_robot(RobotLimits {
            acc_w: f64::NAN,
            ..RobotLimits::default()
        });
        assert_eq!(bad_field(c.validate()), "limits.acc_w");
    }

    #[test]
    fn serde_fills_defaults_and_rejects_unknown_fields() {
        let c: DwaConfig = serde_json::from_str(r#"{"sim_time": 2.5, "weights": {"speed": 2.0}}"#)
            .expect("partial config parses");
        assert_eq!(c.sim_time, 2.5);
        assert_eq!(c.limits, RobotLimits::default());
        assert_eq!(c.weights.speed, 2.0);
        assert_eq!(
            c.weights.goal_heading,
            CriticWeights::default().goal_heading
        );
        assert_eq!(c.w_samples, 20);
        assert_serde_round_trip::<DwaConfig>(r#"{"vmax": 1.0}"#);
        // The robot's limits come from the robot, not from `[dwa]`.
        assert!(serde_json::from_str::<DwaConfig>(r#"{"v_max": 0.5}"#).is_err());
    }
}
