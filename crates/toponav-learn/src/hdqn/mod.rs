//! The learned TopoNav agent: a hierarchical DQN (h-DQN, Kulkarni et al.
//! 2016) on the topological map (paper Sec. III-B "Hierarchical Deep
//! Q-Networks", III "Problem Formulation", IV-C "Hierarchical Policy
//! Learning", IV-B "Reward Structure").
//!
//! - The meta-controller `Q^mu(s, g)` ([`HdqnAgent`]'s meta
//!   [`crate::rl::DqnLearner`]) picks a subgoal among up to
//!   `max_candidates` candidates ([`candidates`]: the goal, Algorithm 2's
//!   generated subgoal, the map's landmark and frontier nodes, free
//!   directions) whenever the previous option ends; it learns from SMDP
//!   transitions whose reward is the paper's total shaped reward
//!   (`RewardShaper`: `alpha r_ex + beta (...) + gamma (...)`, with the
//!   extrinsic `R_goal` and `R_milestone`) summed over the option.
//! - The sub-controller `Q(s, a; g)` picks one of the discrete motion
//!   primitives every `decision_period_s` from a scan summary, the subgoal
//!   in the robot frame and the velocity, learning from an intrinsic reward
//!   (reach bonus, per-decision cost, progress, the paper's `r_ob`); its
//!   exploration is annealed per subgoal category by success rate
//!   ([`crate::rl::GoalEpsilon`]), as h-DQN anneals per goal.
//! - The DWA is kept as a safety shield ([`shield`]): primitives whose
//!   rollout collides are masked.
//! - [`features`] documents both state vectors; [`config`] every setting;
//!   [`persist`] the checkpoint folder.
//!
//! What differs from the paper, and why:
//! - One sub-controller network conditioned on the subgoal (the subgoal
//!   is part of its input) rather than one network per subgoal
//!   (`{Q^g | g in G}`): the subgoals are places that appear during an
//!   episode, so a network per subgoal could never be trained; h-DQN's own
//!   implementation shares one controller network across goals too.
//! - The meta-controller scores a fixed number of candidate slots in a
//!   canonical order (goal first, then Algorithm 1's score), masking empty
//!   ones, instead of a Q-value for an arbitrary set of subgoals.
//! - The "attention-based feature vector `f_t`" enters as each node's
//!   feature `f`, compressed by a fixed random projection to
//!   `feature_dims` values per slot (64 per slot would make the meta state
//!   mostly appearance).
//! - The paper's 3D LiDAR point cloud is the 2D scan plus the elevation
//!   patch's non-traversable cells, as for the DWA.
//! - Training is off-policy DQN with the shield in the loop: the stored
//!   action is the executed one and the next-state mask is the shield's.

pub mod agent;
pub mod candidates;
pub mod config;
pub mod features;
pub mod persist;
pub mod shield;
pub mod stats;
mod step;

pub use agent::HdqnAgent;
pub use config::{default_primitives, HdqnConfig, IntrinsicConfig, SubEpsilonConfig};
pub use features::Category;
pub use stats::{CategoryStats, HdqnStats};
