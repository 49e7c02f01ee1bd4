//! Driving towards a waypoint: the DWA, with a turn in place for waypoints
//! behind a slow robot and a braking turn for waypoints too close to reach
//! at the current speed.

use crate::agent_parts::{turn_in_place, ROTATE_MAX_V};
use crate::dwa::{obstacles_from_observation, DwaConfig, DwaPlanner};
use crate::error::NavError;
use std::f64::consts::FRAC_PI_4;
use toponav_core::{Observation, Pose2, Twist, Vec2};

/// The local planner of the `topomap` agent.
#[derive(Debug)]
pub struct Driver {
    dwa: DwaPlanner,
    rotate_in_place_rad: f64,
    obstacles: Vec<Vec2>,
}

impl Driver {
    /// A driver with a DWA of `dwa`; waypoints at a bearing beyond
    /// `rotate_in_place_rad` (radians) are faced first when slow.
    pub fn new(dwa: DwaConfig, rotate_in_place_rad: f64) -> Result<Self, NavError> {
        Ok(Self {
            dwa: DwaPlanner::new(dwa)?,
            rotate_in_place_rad,
            obstacles: Vec::new(),
        })
    }

    /// The DWA's configuration.
    pub fn config(&self) -> &DwaConfig {
        self.dwa.config()
    }

    /// Sets the control period, seconds (see [`DwaPlanner::set_control_period`]).
    pub fn set_control_period(&mut self, dt: f64) -> Result<(), NavError> {
        self.dwa.set_control_period(dt)
    }

    /// One command towards `w` (odom frame) from `pose`: a turn in place
    /// when `w` is far behind and the robot is slow (as the `frontier`
    /// agent); the same turn, braking, when reaching `w` needs a tighter arc
    /// than the robot can turn at its speed (the DWA would circle it); else
    /// one DWA cycle on the scan and elevation obstacles of `obs`.
    pub fn drive_to(&mut self, obs: &Observation, pose: Pose2, w: Vec2) -> Twist {
        let target = pose.inverse_transform(w);
        let bearing = target.angle();
        let v = obs.odom.twist.v.abs();
        let w_max = self.dwa.config().limits.w_max;
        // The arc through the target tangent to the heading has radius
        // d / (2 sin|bearing|); at speed v the tightest is v / w_max.
        let s = bearing.sin().abs();
        let too_tight = bearing.abs() > FRAC_PI_4 && target.norm() < 2.0 * s * v / w_max;
        let behind = bearing.abs() > self.rotate_in_place_rad && v <= ROTATE_MAX_V;
        if behind || too_tight {
            return turn_in_place(bearing, w_max);
        }
        obstacles_from_observation(obs, &mut self.obstacles);
        self.dwa
            .compute(obs.odom.twist, target, &self.obstacles)
            .twist
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use toponav_core::Odometry;

    fn obs_at(v: f64) -> Observation {
        Observation {
            odom: Odometry {
                twist: Twist::new(v, 0.0),
                ..Odometry::default()
            },
            ..Observation::default()
        }
    }

    #[test]
    fn turns_when_the_waypoint_cannot_be_reached_by_driving_on() {
        let mut d = Driver::new(DwaConfig::default(), 1.6).unwrap();
        let pose = Pose2::default();
        // Behind and slow: turn in place, towards the waypoint's side.
        let t = d.drive_to(&obs_at(0.1), pose, Vec2::new(-2.0, 0.5));
        assert_eq!(t.v, 0.0);
        assert!(t.w > 0.0);
        // Close beside a fast robot: brake and turn (right side: w < 0).
        let t = d.drive_to(&obs_at(0.7), pose, Vec2::new(0.05, -0.3));
        assert_eq!(t.v, 0.0);
        assert!(t.w < 0.0);
        // Far beside the same robot: reachable, the DWA drives.
        let t = d.drive_to(&obs_at(0.7), pose, Vec2::new(1.0, -3.0));
        assert!(t.v > 0.0, "{t:?}");
    }
}
