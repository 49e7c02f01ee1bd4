//! Counters of the learned agent ([`HdqnStats`]) and the persisted part
//! of them.

use super::features::{Category, N_CATEGORIES};
use super::task_reward::TaskRewardSums;
use serde::{Deserialize, Serialize};

/// Weight of the newest loss in the running mean (about the last 100 updates).
const LOSS_EMA: f32 = 0.01;

/// Running loss: the last value and an exponential moving average.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LossTrack {
    /// Loss of the latest update.
    pub last: Option<f32>,
    /// Exponential moving average (weight 0.01 on the newest, i.e. about
    /// the last 100 updates), starting at the first loss.
    pub mean: Option<f32>,
}

impl LossTrack {
    /// Adds one update's loss.
    pub fn push(&mut self, loss: f32) {
        if !loss.is_finite() {
            return;
        }
        self.last = Some(loss);
        self.mean = Some(match self.mean {
            None => loss,
            Some(m) => m + LOSS_EMA * (loss - m),
        });
    }
}

/// Counters kept across episodes and saved in checkpoints.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Counters {
    /// Episodes started (resets).
    pub episodes: u64,
    /// `act` calls with a usable observation.
    pub env_steps: u64,
    /// Sub-controller decisions (primitive choices).
    pub decisions: u64,
    /// Options started, per category (index order of [`Category::ALL`]).
    pub options_started: [u64; N_CATEGORIES],
    /// Options that reached their subgoal, per category.
    pub options_succeeded: [u64; N_CATEGORIES],
    /// Decisions where the shield masked at least one primitive.
    pub shield_masked_decisions: u64,
    /// Decisions where the shield masked every primitive.
    pub shield_all_masked: u64,
    /// New contacts inferred from the scan.
    pub collisions: u64,
    /// Meta-controller losses.
    pub meta_loss: LossTrack,
    /// Sub-controller losses.
    pub sub_loss: LossTrack,
    /// Sub-controller transitions stored by hindsight relabelling.
    #[serde(default)]
    pub hindsight_transitions: u64,
    /// The task reward's parts summed over the last finished episode.
    #[serde(default)]
    pub last_task_reward: TaskRewardSums,
}

/// Per-category counters in [`HdqnStats`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CategoryStats {
    /// Category name (`goal`, `landmark`, `frontier`, `generated`).
    pub name: String,
    /// Options started.
    pub started: u64,
    /// Options that reached their subgoal.
    pub succeeded: u64,
    /// The sub-controller's current exploration epsilon for the category.
    pub epsilon: f32,
}

/// What [`super::HdqnAgent::stats`] reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HdqnStats {
    /// Training mode on.
    pub training: bool,
    /// Episodes started.
    pub episodes: u64,
    /// Control steps (`act` calls) seen.
    pub env_steps: u64,
    /// Sub-controller decisions.
    pub decisions: u64,
    /// Options (subgoals) started.
    pub options: u64,
    /// Meta-controller transitions stored (options finished in training).
    pub meta_transitions: u64,
    /// Sub-controller transitions stored.
    pub sub_transitions: u64,
    /// Meta-controller gradient updates.
    pub meta_updates: u64,
    /// Sub-controller gradient updates.
    pub sub_updates: u64,
    /// Meta replay size.
    pub meta_replay: usize,
    /// Sub replay size.
    pub sub_replay: usize,
    /// Meta-controller epsilon now (its schedule over options).
    pub meta_epsilon: f32,
    /// Flat variant: the sub-controller's scheduled epsilon; hierarchical:
    /// the mean of the per-category epsilons.
    pub sub_epsilon: f32,
    /// Loss of the latest meta update.
    pub last_meta_loss: Option<f32>,
    /// Running mean of the meta loss (about the last 100 updates).
    pub mean_meta_loss: Option<f32>,
    /// Loss of the latest sub update.
    pub last_sub_loss: Option<f32>,
    /// Running mean of the sub loss.
    pub mean_sub_loss: Option<f32>,
    /// Per subgoal category.
    pub categories: Vec<CategoryStats>,
    /// Decisions where the shield masked at least one primitive.
    pub shield_masked_decisions: u64,
    /// Decisions where the shield masked every primitive.
    pub shield_all_masked: u64,
    /// New contacts inferred from the scan.
    pub collisions: u64,
    /// Sub-controller transitions stored by hindsight relabelling.
    pub hindsight_transitions: u64,
    /// The task reward's parts (time, progress, intrinsic, penalty, goal)
    /// summed over the last finished episode.
    pub last_task_reward: TaskRewardSums,
}

impl Counters {
    /// Per-category rows with the given epsilons.
    pub fn categories(&self, eps: impl Fn(Category) -> f32) -> Vec<CategoryStats> {
        Category::ALL
            .iter()
            .map(|&c| CategoryStats {
                name: c.as_str().into(),
                started: self.options_started[c.index()],
                succeeded: self.options_succeeded[c.index()],
                epsilon: eps(c),
            })
            .collect()
    }
}
