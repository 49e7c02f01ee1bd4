//! The `dwa` method: the DWA planner driving straight at the episode goal.

use crate::agent_parts::goal_radius;
use crate::dwa::{obstacles_from_observation, DwaConfig, DwaDecision, DwaPlanner};
use crate::error::NavError;
use toponav_core::{Agent, EpisodeStart, Observation, Twist, Vec2};

/// Contract method name of this agent.
pub const DWA_AGENT_NAME: &str = "dwa";

/// A purely reactive agent: each step it plans a DWA cycle towards the goal
/// on the current LiDAR scan and elevation patch. No map, no memory (so it
/// gets stuck in the local minima DWA is known for).
///
/// Deterministic: the same observations give the same commands.
#[derive(Debug)]
pub struct DwaAgent {
    planner: DwaPlanner,
    /// Goal radius of the current episode, metres.
    goal_radius: f64,
    /// Obstacle buffer, robot frame, reused between steps.
    obstacles: Vec<Vec2>,
    last: Option<DwaDecision>,
}

impl DwaAgent {
    /// An agent with the default critics.
    pub fn new(config: DwaConfig) -> Result<Self, NavError> {
        Ok(Self::with_planner(DwaPlanner::new(config)?))
    }

    /// An agent around an existing planner (custom critics).
    pub fn with_planner(planner: DwaPlanner) -> Self {
        Self {
            planner,
            goal_radius: 0.0,
            obstacles: Vec::new(),
            last: None,
        }
    }

    /// The planner.
    pub fn planner(&self) -> &DwaPlanner {
        &self.planner
    }

    /// Decision of the last planning cycle (`None` before the first, or when
    /// the last step stopped at the goal or on invalid odometry).
    pub fn last_decision(&self) -> Option<DwaDecision> {
        self.last
    }
}

impl Agent for DwaAgent {
    fn name(&self) -> &str {
        DWA_AGENT_NAME
    }

    /// Takes the goal radius and, when valid, the control period `dt` (which
    /// sizes the dynamic window).
    fn reset(&mut self, start: &EpisodeStart) {
        self.goal_radius = goal_radius(start.goal_radius);
        // An invalid dt keeps the configured one.
        let _ = self.planner.set_control_period(start.dt);
        self.last = None;
    }

    /// Goal from `obs.goal` (odom frame) mapped into the robot frame with
    /// `obs.odom.pose`; obstacles from `obs.scan` and `obs.elevation`;
    /// current velocity `obs.odom.twist`. Returns `Twist::ZERO` inside the
    /// goal radius or when the pose or goal is not finite.
    fn act(&mut self, obs: &Observation) -> Twist {
        self.last = None;
        let pose = obs.odom.pose;
        if !pose.is_finite() || !obs.goal.is_finite() {
            return Twist::ZERO;
        }
        let goal = pose.inverse_transform(obs.goal);
        if goal.norm() <= self.goal_radius {
            return Twist::ZERO;
        }
        obstacles_from_observation(obs, &mut self.obstacles);
        let d = self.planner.compute(obs.odom.twist, goal, &self.obstacles);
        self.last = Some(d);
        d.twist
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;
    use toponav_core::{ElevationPatch, LaserScan, Odometry, Pose2};

    fn agent(goal_radius: f64) -> DwaAgent {
        let mut a = DwaAgent::new(DwaConfig::default()).unwrap();
        a.reset(&EpisodeStart {
            goal: Vec2::new(0.0, 0.0),
            goal_radius,
            dt: 0.1,
            seed: 7,
        });
        a
    }

    fn obs(pose: Pose2, twist: Twist, goal: Vec2) -> Observation {
        Observation {
            odom: Odometry {
                pose,
                twist,
                ..Odometry::default()
            },
            goal,
            ..Observation::default()
        }
    }

    #[test]
    fn name_is_the_contract_name() {
        assert_eq!(agent(0.3).name(), "dwa");
    }

    #[test]
    fn stops_inside_goal_radius() {
        let mut a = agent(0.5);
        let o = obs(
            Pose2::new(1.0, 1.0, 0.3),
            Twist::new(0.8, 0.0),
            Vec2::new(1.3, 1.2),
        );
        assert_eq!(a.act(&o), Twist::ZERO);
        assert!(a.last_decision().is_none());
        // Just outside: drives.
        let o = obs(
            Pose2::new(1.0, 1.0, 0.0),
            Twist::new(0.5, 0.0),
            Vec2::new(1.6, 1.0),
        );
        assert!(a.act(&o).v > 0.0);
    }

    #[test]
    fn goal_is_mapped_into_the_robot_frame() {
        let mut a = agent(0.3);
        // Facing +y (north) with the goal north: straight ahead, no turn.
        let o = obs(
            Pose2::new(2.0, -1.0, FRAC_PI_2),
            Twist::new(0.5, 0.0),
            Vec2::new(2.0, 9.0),
        );
        let t = a.act(&o);
        assert!(t.v > 0.5 && t.w == 0.0, "{t:?}");
        // Same pose, goal to the west (robot's left): turns left.
        let o = obs(
            Pose2::new(2.0, -1.0, FRAC_PI_2),
            Twist::new(0.5, 0.0),
            Vec2::new(-8.0, -1.0),
        );
        assert!(a.act(&o).w > 0.0);
    }

    #[test]
    fn uses_scan_and_elevation_obstacles_deterministically() {
        let mut a = agent(0.3);
        let mut o = obs(Pose2::default(), Twist::new(0.5, 0.0), Vec2::new(10.0, 0.0));
        let free = a.act(&o);
        // A wall of scan returns 1.0 m ahead (beams within ±40°).
        o.scan = LaserScan {
            angle_min: -0.7,
            angle_increment: 0.01,
            range_min: 0.05,
            range_max: 30.0,
            ranges: (0..141)
                .map(|i| (1.0 / (-0.7 + 0.01 * i as f64).cos()) as f32)
                .collect(),
            ..LaserScan::default()
        };
        let blocked = a.act(&o);
        assert!(blocked.v < free.v, "{blocked:?} vs {free:?}");
        assert_eq!(a.act(&o), blocked, "deterministic");
        // Elevation: a blocked band 0.9 m ahead also slows the robot.
        let mut a2 = agent(0.3);
        let mut o2 = obs(Pose2::default(), Twist::new(0.5, 0.0), Vec2::new(10.0, 0.0));
        let cells = 41;
        let mut patch = ElevationPatch {
            resolution: 0.1,
            cells,
            heights: vec![0.0; cells * cells],
            traversable: vec![true; cells * cells],
            ..ElevationPatch::default()
        };
        for row in 0..cells {
            patch.traversable[row * cells + 29] = false; // x = +0.9 m
        }
        o2.elevation = patch;
        assert!(a2.act(&o2).v < free.v);
    }

    #[test]
    fn invalid_odometry_stops() {
        let mut a = agent(0.3);
        let o = obs(
            Pose2::new(f64::NAN, 0.0, 0.0),
            Twist::ZERO,
            Vec2::new(5.0, 0.0),
        );
        assert_eq!(a.act(&o), Twist::ZERO);
    }
}
