//! Core types shared by every TopoNav crate.
//!
//! The agent side (map, navigation, learning, baselines) sees the world only
//! through these types, so the same code drives the simulator and a real robot.
//!
//! ```
//! use toponav_core::prelude::*;
//! let robot = Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
//! let goal_world = Vec2::new(1.0, 5.0);
//! let goal_robot = robot.inverse_transform(goal_world);
//! assert!((goal_robot.x - 3.0).abs() < 1e-9 && goal_robot.y.abs() < 1e-9);
//! ```
#![warn(missing_docs)]

pub mod agent;
pub mod detection;
pub mod detector;
pub mod error;
pub mod exact;
pub mod experience;
pub mod fsutil;
pub mod geometry;
pub mod header;
pub mod image;
pub mod msgs;
pub mod parse;
pub mod robot;
pub mod seeds;
pub mod stale;
pub mod trace;

pub use agent::{Agent, AgentError, AgentSummary, EpisodeStart};
pub use detection::{Detection, Detections};
pub use detector::{range_at_bearing, Detector};
pub use error::CoreError;
pub use experience::{Experience, Keyframe};
pub use geometry::{normalize_angle, Pose2, Twist, Vec2};
pub use image::{CameraIntrinsics, Image};
pub use msgs::{ElevationPatch, Header, LaserScan, Observation, Odometry};
pub use robot::RobotLimits;
pub use seeds::SeedRange;
pub use stale::{SensorEvent, StaleGuard};
pub use trace::{AgentTrace, CandidateView, GridView, MetaDecision, SubDecision};

/// Everything a user of the core usually needs.
pub mod prelude {
    pub use crate::agent::{Agent, AgentError, AgentSummary, EpisodeStart};
    pub use crate::detection::{Detection, Detections};
    pub use crate::detector::{range_at_bearing, Detector};
    pub use crate::experience::{Experience, Keyframe};
    pub use crate::geometry::{normalize_angle, Pose2, Twist, Vec2};
    pub use crate::image::{CameraIntrinsics, Image};
    pub use crate::msgs::{ElevationPatch, Header, LaserScan, Observation, Odometry};
    pub use crate::seeds::SeedRange;
}
