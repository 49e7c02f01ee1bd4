//! The robot's kinematic limits: one struct that the simulator's robot
//! (`[sim.robot]`, which checks their ranges) and every local planner (the
//! DWA) share, so that a controller never plans with limits the robot does
//! not have.

use serde::{Deserialize, Serialize};

/// Body size and velocity, acceleration and timing limits of a
/// differential-drive robot (defaults: the paper's Clearpath Jackal, capped
/// at 1 m/s). In a config file these are keys of `[sim.robot]`; the DWA's
/// section `[dwa]` does not repeat them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotLimits {
    /// Body radius, metres (Jackal footprint ~0.5 x 0.43 m: a 0.3 m disk).
    pub radius: f64,
    /// Maximum forward speed, m/s, robot frame (Jackal's 2.0 m/s capped at
    /// 1.0 for safety).
    pub v_max: f64,
    /// Maximum reverse speed, m/s, robot frame (a positive number; 0 = no
    /// reversing, as Nav2 DWB's `min_vel_x = 0`).
    pub v_reverse_max: f64,
    /// Maximum angular speed magnitude, rad/s.
    pub w_max: f64,
    /// Linear acceleration (and deceleration) limit, m/s^2.
    pub acc_v: f64,
    /// Angular acceleration limit, rad/s^2.
    pub acc_w: f64,
    /// Control period, seconds (10 Hz): one command per period, and the
    /// DWA's dynamic window is what is reachable within it.
    pub dt: f64,
}

impl Default for RobotLimits {
    fn default() -> Self {
        Self {
            radius: 0.3,
            v_max: 1.0,
            v_reverse_max: 0.0,
            w_max: 2.0,
            acc_v: 1.0,
            acc_w: 3.0,
            dt: 0.1,
        }
    }
}

impl RobotLimits {
    /// The lowest linear velocity, m/s, robot frame: `-v_reverse_max`.
    #[inline]
    pub fn v_min(&self) -> f64 {
        -self.v_reverse_max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn v_min_is_minus_the_reverse_speed() {
        assert_eq!(RobotLimits::default().v_min(), 0.0);
        let r = RobotLimits {
            v_reverse_max: 0.4,
            ..RobotLimits::default()
        };
        assert_eq!(r.v_min(), -0.4);
    }
}
