//! TopoNav's navigation logic: Algorithm 1 (landmark selection) and
//! Algorithm 2 (map generation and navigation) as the `toponav-heuristic` agent.

mod agent;
pub mod bookkeeping;
mod config;
pub mod prior;
pub mod scan_space;
pub mod selection;

pub use agent::TopoNavAgent;
pub use bookkeeping::{Exploration, MapBookkeeping};
pub use config::TopoNavAgentConfig;
pub use prior::{prior_topomap, PRIOR_SUBGOAL_SPACING_M};
pub use selection::{
    goal_directedness, novelty, score, select_landmark, Candidate, SelectionConfig,
};
