//! The `Agent` seam: whatever turns observations into velocity commands.

use crate::experience::Experience;
use crate::geometry::{Pose2, Twist, Vec2};
use crate::msgs::Observation;
use crate::trace::AgentTrace;

/// Why an agent refused a prior map ([`Agent::set_prior_map`]) or a prior
/// traversal ([`Agent::set_experience`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AgentError {
    /// The method keeps no topological map, so it takes no prior one.
    #[error("method `{method}` keeps no topological map")]
    NoTopologicalMap {
        /// Contract name of the method.
        method: String,
    },
    /// The method uses no prior traversal.
    #[error("method `{method}` uses no prior experience")]
    NoExperience {
        /// Contract name of the method.
        method: String,
    },
    /// The prior traversal holds no keyframe to follow.
    #[error("{method}: the prior traversal has no keyframes")]
    EmptyExperience {
        /// Contract name of the method.
        method: String,
    },
    /// The prior map's `topomap.json` text could not be read.
    #[error("{message}")]
    BadPriorMap {
        /// What the map reader said (it names the map and the field).
        message: String,
    },
    /// The prior map's landmark features have another length than the
    /// agent's configuration.
    #[error("prior map: feature_len {found} does not fit this configuration ({expected})")]
    PriorMapFeatureLen {
        /// The prior map's feature length, values.
        found: usize,
        /// The agent's `feature_len`, values.
        expected: usize,
    },
}

/// What an agent is told when an episode starts.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeStart {
    /// Goal in the odom frame, metres.
    pub goal: Vec2,
    /// Radius around the goal that counts as reached, metres.
    pub goal_radius: f64,
    /// Control period, seconds.
    pub dt: f64,
    /// Seed for any randomness the agent uses in this episode.
    pub seed: u64,
}

/// What an agent reports about its episode beyond the ground-truth metrics:
/// its reward terms and its topological map, in the odom frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AgentSummary {
    /// Per-term reward sums over the episode, `(name, value)` (paper's names).
    pub reward_terms: Vec<(String, f64)>,
    /// The topological map as `topomap.json` text (schema 1), if the agent keeps one.
    pub topomap_json: Option<String>,
    /// Map nodes: position (odom frame, metres) and kind name.
    pub nodes: Vec<(Vec2, String)>,
    /// Map edges as position pairs (odom frame, metres).
    pub edges: Vec<(Vec2, Vec2)>,
    /// Subgoals in the order they were chosen (odom frame, metres).
    pub subgoals: Vec<Vec2>,
    /// Free-form counters (for example `"stuck_recoveries"`).
    pub counters: Vec<(String, f64)>,
}

/// A navigation method, evaluated as one row of a results table.
///
/// Agents never see the simulator: only observations in core's types, so the
/// same code runs on a robot.
///
/// To evaluate a method of your own, implement this trait (only
/// [`Agent::name`], [`Agent::reset`] and [`Agent::act`] are required),
/// register a factory for it in `toponav_eval::MethodRegistry` under the
/// name `name` returns, and pass the registry to
/// `toponav_eval::run_plan_with`: it runs on the same episodes, seeds,
/// robot limits and time limits as the built-in methods, and its rows go
/// into the same `results.json` and `REPORT.md`. A complete, runnable
/// example (a potential-field controller against `dwa`):
/// `cargo run --release -p toponav-eval --example custom_method`
/// (`crates/toponav-eval/examples/custom_method.rs`).
pub trait Agent: Send {
    /// Contract name of the method (for example `"dwa"`).
    fn name(&self) -> &str;
    /// Starts a new episode.
    fn reset(&mut self, start: &EpisodeStart);
    /// Chooses the velocity command for this control step.
    fn act(&mut self, obs: &Observation) -> Twist;
    /// Gives the agent a topological map from an earlier run (`topomap.json`
    /// text, already in this episode's odom frame), kept across resets.
    /// Methods without a map refuse.
    fn set_prior_map(&mut self, topomap_json: &str) -> Result<(), AgentError> {
        let _ = topomap_json;
        Err(AgentError::NoTopologicalMap {
            method: self.name().to_string(),
        })
    }
    /// Whether [`Agent::set_prior_map`] can succeed (a method that keeps a
    /// topological map; default: no). The harness asks before it builds a
    /// prior map for the agent.
    fn accepts_prior_map(&self) -> bool {
        false
    }
    /// Whether the method needs a prior traversal ([`Agent::set_experience`])
    /// before its episodes (default: no).
    fn needs_experience(&self) -> bool {
        false
    }
    /// Whether the method can use a prior traversal when one is offered
    /// (the evaluation's same-prior arm) though it does not need one
    /// (default: exactly when it needs one).
    fn accepts_experience(&self) -> bool {
        self.needs_experience()
    }
    /// Gives the agent a prior traversal of this environment, kept across
    /// resets (poses in the map frame). Methods that use none refuse.
    fn set_experience(&mut self, experience: &Experience) -> Result<(), AgentError> {
        let _ = experience;
        Err(AgentError::NoExperience {
            method: self.name().to_string(),
        })
    }
    /// Tells the agent where the coming episode starts in the map frame of
    /// its experience (metres, radians), as an operator sets a robot's
    /// initial pose on a prior map. Called before [`Agent::reset`]; the
    /// default ignores it.
    fn set_initial_pose(&mut self, pose_in_map: Pose2) {
        let _ = pose_in_map;
    }
    /// Whether the agent learns across the episodes of one world (lifelong
    /// navigation): the harness then runs a world's episodes in order with
    /// one agent instead of a fresh agent per episode (default: no).
    fn lifelong(&self) -> bool {
        false
    }
    /// What the agent knows about its episode (default: nothing).
    fn summary(&self) -> AgentSummary {
        AgentSummary::default()
    }
    /// Turns decision tracing on or off (default: the agent keeps no
    /// trace). Tracing only reads: the episode is the same either way.
    fn set_tracing(&mut self, on: bool) {
        let _ = on;
    }
    /// The agent's latest decisions ([`AgentTrace`]), while tracing is on
    /// (default: `None`).
    fn trace(&self) -> Option<AgentTrace> {
        None
    }
}
