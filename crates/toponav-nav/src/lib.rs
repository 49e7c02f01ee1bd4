//! Navigation algorithms of TopoNav.
//!
//! The Dynamic Window Approach (Fox, Burgard & Thrun 1997, "The Dynamic
//! Window Approach to Collision Avoidance") keeps the robot safe in the
//! paper's pipeline. It is built like Nav2's DWB: a
//! [`TrajectoryGenerator`](dwa::TrajectoryGenerator) samples the velocities
//! reachable within one control period and rolls each out as an exact
//! unicycle arc; small [`Critic`](dwa::Critic)s score or reject each
//! trajectory; [`DwaPlanner`](dwa::DwaPlanner) normalises and sums their
//! costs and picks the cheapest. [`DwaAgent`] wraps it as the `dwa` method.
//!
//! Everything the planner sees is in the robot frame (x forward, y left).
//!
//! ```
//! use toponav_nav::prelude::*;
//!
//! let config = DwaConfig::default();
//! let mut planner = DwaPlanner::new(config.clone()).unwrap();
//! // A wall 1.3 m ahead, 3 m wide, and the goal right behind it.
//! let wall: Vec<Vec2> = (-75..=75).map(|i| Vec2::new(1.3, i as f64 * 0.02)).collect();
//! let goal = Vec2::new(3.0, 0.0);
//! let d = planner.compute(Twist::new(0.6, 0.0), goal, &wall);
//! assert!(!d.recovery && d.n_valid < d.n_samples);
//!
//! // The chosen trajectory keeps the footprint (plus margin) off the wall...
//! let best = planner.generator().trajectory(d.best_index.unwrap());
//! for pose in best.poses {
//!     let clearance = wall.iter().map(|p| p.dist(pose.position())).fold(f64::MAX, f64::min);
//!     assert!(clearance >= config.limits.radius + config.safety_margin);
//! }
//! // ...and the fastest straight candidate (0.7 m/s for 1.5 s ends 0.25 m
//! // from the wall) was rejected.
//! let (i, fastest) = planner
//!     .generator()
//!     .iter()
//!     .enumerate()
//!     .filter(|(_, t)| t.twist.w == 0.0)
//!     .last()
//!     .unwrap();
//! assert!((fastest.twist.v - 0.7).abs() < 1e-9);
//! assert!(planner.total_costs()[i].is_infinite());
//! assert!(d.twist.v < 0.7);
//! ```
#![warn(missing_docs)]

mod agent_parts;
pub mod dwa;
pub mod dwa_agent;
pub mod error;
pub mod experience;
pub mod frontier;
pub mod ltvn;
pub mod placenav;
pub mod reward;
pub mod topomap;
pub mod toponav;
pub mod ving;

pub use agent_parts::turn_in_place;
pub use dwa::{
    add_elevation_obstacles, obstacles_from_scan, Critic, DwaConfig, DwaContext, DwaDecision,
    DwaPlanner, Trajectory, TrajectoryGenerator,
};
pub use dwa_agent::{DwaAgent, DWA_AGENT_NAME};
pub use error::NavError;
pub use experience::ExperienceConfig;
pub use frontier::{FrontierAgent, FrontierConfig, FrontierRule};
pub use ltvn::LtvnAgent;
pub use placenav::PlaceNavAgent;
pub use reward::{RewardConfig, RewardShaper, RewardTerms};
pub use topomap::{TopomapAgent, TopomapConfig};
pub use toponav::{TopoNavAgent, TopoNavAgentConfig};
pub use ving::VingAgent;

/// Everything a user of the navigation crate usually needs.
pub mod prelude {
    pub use crate::dwa::{
        add_elevation_obstacles, arc_pose, obstacles_from_scan, Critic, CriticWeights, DwaConfig,
        DwaContext, DwaDecision, DwaPlanner, Normalization, Trajectory, TrajectoryGenerator,
    };
    pub use crate::dwa_agent::DwaAgent;
    pub use crate::error::NavError;
    pub use toponav_core::{Pose2, Twist, Vec2};
}
