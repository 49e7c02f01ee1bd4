//! The learning core of the hierarchical DQN (paper Sec. III-B "Hierarchical
//! Deep Q-Networks", after Kulkarni et al. 2016, h-DQN): a meta-controller
//! `Q^mu(s, g)` picks subgoals and a sub-controller `Q(s, a; g)` picks
//! primitive actions; each level is one [`DqnLearner`] with its own replay
//! buffer, target network and Adam state (the paper trains "with separate
//! replay buffers and target networks for each level").
//!
//! - [`mlp`]: the Q-network, a ReLU multilayer perceptron over a
//!   [`crate::nn::ParamStore`].
//! - [`qnet`]: one Q-learning update of a batch (Huber loss, optional
//!   Double-DQN target, per-transition discount exponent for SMDP option
//!   transitions, action masks, gradient clipping, Adam, target updates).
//! - [`replay`]: the ring replay buffer.
//! - [`schedule`]: epsilon-greedy, linear annealing and h-DQN's per-goal
//!   success-rate annealing.
//! - [`config`]: [`DqnConfig`] with the paper's values.
//! - [`agent`]: [`DqnLearner`], gluing the above, with exact-resume
//!   checkpoints; [`OptionRun`] accumulates a meta-controller transition.
//! - [`bench`]: the reference update rate reported by `toponav bench`.

pub mod agent;
pub mod bench;
pub mod config;
pub mod mlp;
pub mod qnet;
pub mod replay;
pub mod schedule;

pub use agent::{DqnLearner, OptionRun};
pub use bench::reference_update_rate;
pub use config::DqnConfig;
pub use mlp::{Mlp, MlpCache};
pub use qnet::{QNet, UpdateSettings, UpdateStats};
pub use replay::{Batch, ReplayBuffer, Transition};
pub use schedule::{epsilon_greedy, greedy, GoalEpsilon, LinearSchedule};
