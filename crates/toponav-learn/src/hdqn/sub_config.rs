//! Settings of the learned agent's sub-controller: its intrinsic reward
//! ([`IntrinsicConfig`]) and its per-category exploration
//! ([`SubEpsilonConfig`]); part of [`super::HdqnConfig`].

use crate::rl::GoalEpsilon;
use serde::{Deserialize, Serialize};

/// Intrinsic reward of the sub-controller, per decision (h-DQN's critic
/// reward for reaching the subgoal, plus dense terms we add).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IntrinsicConfig {
    /// Reward for reaching the subgoal (the option ends, terminal for the
    /// sub-controller). Ours: 1.0 (Kulkarni et al. give 1 for reaching).
    pub reach_bonus: f64,
    /// Cost of each decision (subtracted), so faster is better. Ours: 0.01.
    pub step_cost: f64,
    /// Reward per metre of progress toward the subgoal during the decision
    /// (negative when moving away). Ours: 0.5, so a 10 m option earns about
    /// 5 from progress against 1 from the reach bonus.
    pub progress_weight: f64,
    /// Multiplies the paper's `R_obstacle` (`toponav.reward.r_obstacle`,
    /// the `r_ob` term) for each new contact during the decision. Ours: 1.0
    /// (the penalty is the paper's constant).
    pub collision_weight: f64,
}

impl Default for IntrinsicConfig {
    fn default() -> Self {
        Self {
            reach_bonus: 1.0,
            step_cost: 0.01,
            progress_weight: 0.5,
            collision_weight: 1.0,
        }
    }
}

/// h-DQN's per-goal exploration of the sub-controller ([`GoalEpsilon`])
/// over the subgoal categories (goal, landmark, frontier, generated).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SubEpsilonConfig {
    /// Attempts per category remembered for the success rate. Ours: 100.
    pub window: usize,
    /// Floor of epsilon. Ours: 0.05.
    pub eps_min: f32,
    /// Ceiling (the value of an untried category). Ours: 1.0 (Kulkarni et al.).
    pub eps_max: f32,
    /// Attempts of a category over which its ramp falls from `eps_max` to
    /// `eps_min` (0 = success rate only). Ours: 300 (on the test world,
    /// 2 000 left the sub-controller exploring at random for most of 600
    /// training episodes; 300 reached 60-75 % option success by then).
    pub anneal_attempts: u64,
    /// Once the ramp has run out, epsilon still follows the category's
    /// failure rate up to this ceiling, so exploration comes back when the
    /// sub-controller starts failing. Ours: 0.3 (before: none, and a
    /// category's epsilon could never rise again from its floor).
    pub adaptive_ceiling: f32,
}

impl Default for SubEpsilonConfig {
    fn default() -> Self {
        Self {
            window: 100,
            eps_min: 0.05,
            eps_max: 1.0,
            anneal_attempts: 300,
            adaptive_ceiling: 0.3,
        }
    }
}

impl SubEpsilonConfig {
    /// The tracker for `n` categories.
    pub fn build(&self, n: usize) -> GoalEpsilon {
        GoalEpsilon::new(
            n,
            self.window,
            self.eps_min,
            self.eps_max,
            self.anneal_attempts,
        )
        .with_adaptive_ceiling(self.adaptive_ceiling)
    }
}
