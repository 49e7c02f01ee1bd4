//! A seeded 2D/2.5D navigation simulator for TopoNav.
#![warn(missing_docs)]

pub mod bench;
pub mod config;
pub mod coverage;
pub mod env;
pub mod error;
pub mod faults;
pub mod planner;
pub mod robot;
pub mod scenario;
pub mod sensors;
pub mod world;

pub use config::SimConfig;
pub use env::{Env, EpisodeStats, StepOutcome};
pub use error::SimError;
pub use scenario::Scenario;
