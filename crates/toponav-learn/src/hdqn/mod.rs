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
//!   from SMDP transitions whose reward is the paper's total shaped reward
//!   (`RewardShaper`: `alpha r_ex + beta (...) + gamma (...)`, with the
//!   extrinsic `R_goal` and `R_milestone`), weighted by
//!   `meta_shaped_weight`, plus `meta_goal_bonus` at the goal, summed over
//!   the option with discounting.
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
//! - The meta-controller's reward scales the shaped total down (0.1) and
//!   adds a goal bonus (see [`HdqnConfig::meta_shaped_weight`]): with the
//!   default reward weights the exploration terms pay about as much for
//!   wandering as `R_goal` does for arriving, and the learned
//!   meta-controller then explores instead of arriving. `1` and `0` give
//!   the paper's reward as is.
//! - Options also end when they stall (no progress for
//!   `toponav.stuck_timeout_s`, the heuristic agent's rule), not only at
//!   the subgoal or the time-out; the paper gives no termination rule.

// The agent and its control step: `agent` (the type, its constructor,
// accessors and `Agent` impl), `episode` (per-episode state), `step` (the
// control step and the sub-controller's decisions), `options` (the
// meta-controller's option ends and subgoal choice), `episode_end`.
pub mod agent;
mod episode;
mod episode_end;
pub mod external;
mod options;
mod step;
// Subgoal candidates: one candidate, and the pool of a decision.
pub mod candidate_pool;
pub mod candidates;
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

pub use agent::HdqnAgent;
pub use config::{default_primitives, HdqnConfig, IntrinsicConfig, SubEpsilonConfig};
pub use external::{ExternalPolicy, Level, MetaQuery, PendingRewards, SharedPolicy, SubQuery};
pub use features::Category;
pub use stats::{CategoryStats, HdqnStats};
