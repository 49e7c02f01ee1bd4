//! The Dynamic Window Approach (Fox, Burgard & Thrun 1997), shaped like
//! Nav2's DWB: a [`TrajectoryGenerator`] plus a list of small [`Critic`]s,
//! combined by [`DwaPlanner`].

pub mod clearance_field;
pub mod config;
pub mod critic;
pub mod critics;
pub mod generator;
pub mod obstacles;
pub mod planner;
pub mod point_grid;
pub mod recovery;
pub mod trajectory;

pub use clearance_field::ClearanceField;
pub use config::{CriticWeights, DwaConfig, Normalization};
pub use critic::{Critic, DwaContext};
pub use critics::{
    FreeSpaceCritic, GoalDistanceCritic, GoalHeadingCritic, ObstacleCritic, SpeedCritic,
};
pub use generator::{DynamicWindow, TrajectoryGenerator};
pub use obstacles::{add_elevation_obstacles, obstacles_from_observation, obstacles_from_scan};
pub use planner::{DwaDecision, DwaPlanner};
pub use point_grid::PointGrid;
pub use trajectory::{arc_pose, Trajectory};
