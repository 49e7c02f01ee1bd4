//! The learned TopoNav agent: a hierarchical DQN (h-DQN, Kulkarni et al.
//! 2016) on the topological map (paper Sec. III-B "Hierarchical Deep
//! Q-Networks", III "Problem Formulation", IV-C "Hierarchical Policy
//! Learning", IV-B "Reward Structure").
//!
//! - The meta-controller `Q^mu(s, g)` ([`slotq::SlotQ`]: one network
//!   scoring each candidate from the state and the candidate) picks a
//!   subgoal among up to `max_candidates` candidates ([`candidates`]: the
//!   goal, Algorithm 2's generated subgoal, the map's landmark and frontier
//!   nodes, free directions) whenever the previous option ends; it learns
//!   from SMDP transitions whose reward is the task reward
//!   ([`task_reward`]: a time cost, the paper's shaped terms with first
//!   visits only and capped per episode, a goal bonus, and potential-based
//!   goal progress), summed over the option with discounting; it makes
//!   `meta_replay_ratio` updates per new option.
//! - The sub-controller `Q(s, a; g)` picks one of the discrete motion
//!   primitives every `decision_period_s` from a scan summary, the subgoal
//!   in the robot frame and the velocity, learning from an intrinsic reward
//!   (reach bonus, per-decision cost, progress, the paper's `r_ob`); its
//!   exploration is annealed per subgoal category by success rate
//!   ([`crate::rl::GoalEpsilon`]), as h-DQN anneals per goal.
//! - The DWA is kept as a safety shield ([`shield`]): primitives whose
//!   rollout collides are masked.
//! - [`features`] documents both state vectors ([`meta_state`] builds the
//!   meta-controller's); [`candidate_pool`] the candidates' slot order;
//!   [`config`] every setting; [`persist`] the checkpoint folder.
//!
//! What differs from the paper, and why:
//! - One sub-controller network conditioned on the subgoal (the subgoal
//!   is part of its input) rather than one network per subgoal
//!   (`{Q^g | g in G}`): the subgoals are places that appear during an
//!   episode, so a network per subgoal could never be trained; h-DQN's own
//!   implementation shares one controller network across goals too.
//! - The candidates are at most `max_candidates` (goal first, then by
//!   Algorithm 1's score), not the whole map: the state holds a bounded
//!   number of subgoal descriptions.
//! - The "attention-based feature vector `f_t`" enters as each node's
//!   feature `f`, compressed by a fixed random projection to
//!   `feature_dims` values per slot (64 per slot would make the meta state
//!   mostly appearance).
//! - The paper's 3D LiDAR point cloud is the 2D scan plus the elevation
//!   patch's non-traversable cells, as for the DWA.
//! - Training is off-policy DQN with the shield in the loop: the stored
//!   action is the executed one and the next-state mask is the shield's.
//! - The meta-controller's reward is the task reward, not the paper's total
//!   as is: read literally, the exploration terms pay for wandering (new
//!   ground, every subgoal reached, revisits included) about as much as
//!   `R_goal` pays for arriving, with no time cost, and a learned
//!   meta-controller then explores instead of arriving. The task reward
//!   keeps the paper's terms, bounded (see [`task_reward`]).
//! - Candidates also come from openings in the current scan
//!   ([`openings`]), the LiDAR's frontier, and the slots are not cut by
//!   Euclidean goal-directedness alone (see [`candidate_pool`]).
//! - `hdqn.grid` (the `toponav-grid` variant, not the paper's method) adds
//!   a metric occupancy grid and the distance to the goal through it
//!   ([`grid_memory`]); the paper-faithful `toponav` has none.
//! - The sub-controller also learns from hindsight relabelling of failed
//!   options (Andrychowicz et al. 2017).
//! - Options also end when they stall (no progress for
//!   `toponav.stuck_timeout_s`, the heuristic agent's rule), not only at
//!   the subgoal or the time-out; the paper gives no termination rule.

// The agent and its control step: `agent` (the type, its constructor,
// accessors and `Agent` impl), `episode` (per-episode state), `step` (the
// control step and the sub-controller's decisions), `options` (the
// meta-controller's option ends and subgoal choice), `episode_end`,
// `probe` (the sub-controller alone, for the training loop's probes).
pub mod agent;
mod episode;
mod episode_end;
pub mod external;
pub mod grid_memory;
mod hindsight;
mod options;
pub mod probe;
pub mod rules;
mod step;
mod tracing;
// Subgoal candidates: one candidate, and the pool of a decision.
pub mod candidate_pool;
pub mod candidates;
pub mod openings;
// State vectors: dimensions and the sub-controller's state, the
// meta-controller's state with the feature projection.
pub mod features;
pub mod meta_state;
// Learning and settings.
pub mod config;
pub mod persist;
pub mod shield;
pub mod slotq;
pub mod stats;
pub mod sub_config;
pub mod task_reward;

pub use agent::HdqnAgent;
pub use config::{default_primitives, HdqnConfig, IntrinsicConfig, SubEpsilonConfig};
pub use external::{ExternalPolicy, Level, MetaQuery, PendingRewards, SharedPolicy, SubQuery};
pub use features::Category;
pub use rules::{Driver, MetaRule};
pub use stats::{CategoryStats, HdqnStats};
pub use task_reward::{TaskRewardConfig, TaskRewardSums};
