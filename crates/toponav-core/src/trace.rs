//! What an agent chose at its latest decisions, for recorders that show
//! the agent's mind on a timeline (`toponav run --rerun`). An agent fills
//! an [`AgentTrace`] only after [`crate::Agent::set_tracing`] turned it
//! on; tracing only reads, so the episode is the same with or without it.

use crate::geometry::{Twist, Vec2};

/// The agent's latest choices and what it keeps besides its map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AgentTrace {
    /// Per-term reward sums so far this episode, `(name, value)` (the
    /// names and values of [`crate::AgentSummary::reward_terms`]).
    pub reward_terms: Vec<(String, f64)>,
    /// The latest high-level decision (the h-DQN's meta-controller or
    /// Algorithm 1), if the agent makes them.
    pub meta: Option<MetaDecision>,
    /// The latest primitive decision of a learned sub-controller.
    pub sub: Option<SubDecision>,
    /// The route the agent is following, odom frame, metres (baselines
    /// that plan one; empty otherwise).
    pub route: Vec<Vec2>,
    /// The occupancy grid the agent keeps (`frontier`), if any.
    pub grid: Option<GridView>,
    /// Frontier targets the agent considers, odom frame, metres.
    pub frontiers: Vec<Vec2>,
}

/// One high-level decision: the candidate slots and the one chosen.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MetaDecision {
    /// 1 for the episode's first decision, then counting up: a recorder
    /// logs a decision when this changes.
    pub index: u64,
    /// When it was taken, seconds since the episode started.
    pub time_s: f64,
    /// The candidates, in slot order.
    pub candidates: Vec<CandidateView>,
    /// Index into `candidates` of the chosen subgoal.
    pub chosen: usize,
    /// How the option this decision ended went: `Some(true)` reached,
    /// `Some(false)` failed or timed out, `None` for the first decision.
    pub previous_outcome: Option<bool>,
}

/// One candidate slot of a [`MetaDecision`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CandidateView {
    /// Position, odom frame, metres.
    pub position: Vec2,
    /// Its kind (`goal`, `landmark`, `frontier`, `generated`).
    pub category: String,
    /// The meta-controller's Q-value of the slot (`None` for a rule).
    pub q: Option<f64>,
    /// Algorithm 1's score of the slot (novelty x goal-directedness
    /// weighting, unitless).
    pub score: f64,
    /// `N(l)`, in `(0, 1]`.
    pub novelty: f64,
    /// `GD(l)`, unitless.
    pub goal_directedness: f64,
}

/// One primitive decision of a sub-controller.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SubDecision {
    /// 1 for the episode's first, then counting up.
    pub index: u64,
    /// The primitive chosen (index into the primitive set).
    pub action: usize,
    /// Its command: `v` m/s, `w` rad/s (robot frame).
    pub command: Twist,
    /// The shield's mask: which primitives were allowed.
    pub allowed: Vec<bool>,
    /// The option's target, odom frame, metres.
    pub target: Vec2,
}

/// An occupancy grid, row-major from `origin` (the lower-left corner of
/// cell 0, odom frame, metres), rows along +y.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GridView {
    /// Lower-left corner of cell (0, 0), odom frame, metres.
    pub origin: Vec2,
    /// Cell edge, metres.
    pub resolution_m: f64,
    /// Cells along x.
    pub width: usize,
    /// Cells along y.
    pub height: usize,
    /// `width * height` values: -1 unknown, 0 free, 100 occupied (the
    /// `nav_msgs/OccupancyGrid` convention).
    pub cells: Vec<i8>,
}
