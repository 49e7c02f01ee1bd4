//! The robot's kinematic limits: one struct that the simulator's robot
//! (`[sim.robot]`) and every local planner (the DWA) share, so that a
//! controller never plans with limits the robot does not have.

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

    /// Checks every field against its range; the error names the field
    /// under `prefix` (for example `sim.robot.v_max`).
    pub fn validate(&self, prefix: &str) -> Result<(), crate::CoreError> {
        let bad = |field: &str, message: &str| crate::CoreError::OutOfRange {
            field: format!("{prefix}{field}"),
            message: message.to_string(),
        };
        let pos = |v: f64, f: &str| {
            (v.is_finite() && v > 0.0)
                .then_some(())
                .ok_or_else(|| bad(f, &format!("must be finite and > 0, got {v}")))
        };
        pos(self.radius, "radius")?;
        pos(self.v_max, "v_max")?;
        if !(self.v_reverse_max.is_finite() && self.v_reverse_max >= 0.0) {
            return Err(bad(
                "v_reverse_max",
                &format!("must be finite and >= 0, got {}", self.v_reverse_max),
            ));
        }
        pos(self.w_max, "w_max")?;
        pos(self.acc_v, "acc_v")?;
        pos(self.acc_w, "acc_w")?;
        pos(self.dt, "dt")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_v_min_is_minus_the_reverse_speed() {
        let l = RobotLimits::default();
        l.validate("").unwrap();
        assert_eq!(l.v_min(), 0.0);
        let r = RobotLimits {
            v_reverse_max: 0.4,
            ..l
        };
        assert_eq!(r.v_min(), -0.4);
    }

    #[test]
    fn a_bad_field_is_named_with_its_prefix() {
        let l = RobotLimits {
            acc_w: f64::NAN,
            ..RobotLimits::default()
        };
        let e = l.validate("sim.robot.").unwrap_err().to_string();
        assert!(e.starts_with("sim.robot.acc_w:"), "{e}");
        let l = RobotLimits {
            v_reverse_max: -1.0,
            ..RobotLimits::default()
        };
        assert!(l
            .validate("")
            .unwrap_err()
            .to_string()
            .starts_with("v_reverse_max"));
    }
}
