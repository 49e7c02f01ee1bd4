//! Settings of one DQN learner (one level of the h-DQN). The paper gives
//! the optimiser (Adam), the learning rate (1e-4) and the batch size (128)
//! (Sec. IV-A, "Implementation Details"), and says each level has its own
//! replay buffer and target network (Sec. III-B); everything else is a
//! DQN default (Mnih et al. 2015 / Kulkarni et al. 2016) and documented as
//! ours.

use super::qnet::UpdateSettings;
use super::schedule::LinearSchedule;
use crate::error::LearnError;
use serde::{Deserialize, Serialize};

/// DQN learner settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DqnConfig {
    /// Hidden layer widths of the Q-network MLP (ReLU). Ours: `[256, 256]`
    /// (the reference network 64-256-256-7); the paper gives none.
    pub hidden: Vec<usize>,
    /// Adam learning rate. Paper: 1e-4.
    pub lr: f32,
    /// Transitions per gradient update. Paper: 128.
    pub batch_size: usize,
    /// Discount per primitive step; an option of `k` steps is discounted
    /// by `gamma^k`. Ours: 0.99 (the paper gives no value).
    pub gamma: f32,
    /// Replay buffer capacity, transitions. Ours: 100 000 (a tenth of the
    /// paper's 1 M training steps).
    pub replay_capacity: usize,
    /// Transitions stored before the first update (at least `batch_size`
    /// are always required). Ours: 1 000.
    pub learning_starts: usize,
    /// Observed transitions per gradient update. Ours: 4 (Mnih et al.).
    pub train_every: usize,
    /// Gradient updates between target-network updates. Ours: 1 000.
    pub target_update_period: u64,
    /// Target update `target <- tau * online + (1 - tau) * target` every
    /// `target_update_period` updates: 1 = hard copy (DQN; ours), below 1
    /// = Polyak averaging (use with a period of 1).
    pub target_tau: f32,
    /// Double-DQN target (online argmax, target value). Ours: false (the
    /// plain DQN target of h-DQN).
    pub double_dqn: bool,
    /// Huber loss threshold on the TD error (quadratic inside, linear
    /// outside). Ours: 1 (DQN's error clipping).
    pub huber_delta: f32,
    /// Rescale the gradient to this global L2 norm when it is larger;
    /// `None` = no clipping. Ours: 10.
    pub grad_clip_norm: Option<f32>,
    /// Exploration epsilon against observed transitions (for the
    /// meta-controller: options). Ours: 1 -> 0.05 over 100 000.
    pub epsilon: LinearSchedule,
}

impl Default for DqnConfig {
    fn default() -> Self {
        Self {
            hidden: vec![256, 256],
            lr: 1e-4,
            batch_size: 128,
            gamma: 0.99,
            replay_capacity: 100_000,
            learning_starts: 1_000,
            train_every: 4,
            target_update_period: 1_000,
            target_tau: 1.0,
            double_dqn: false,
            huber_delta: 1.0,
            grad_clip_norm: Some(10.0),
            epsilon: LinearSchedule::new(1.0, 0.05, 100_000),
        }
    }
}

impl DqnConfig {
    /// Checks ranges; errors name the field as `{prefix}.{field}` (e.g.
    /// `prefix = "hdqn.meta"`; an empty prefix gives the bare field).
    pub fn validate(&self, prefix: &str) -> Result<(), LearnError> {
        let bad = |f: &str, m: &str| {
            Err(LearnError::Config {
                field: if prefix.is_empty() {
                    f.to_string()
                } else {
                    format!("{prefix}.{f}")
                },
                message: m.into(),
            })
        };
        if self.hidden.len() > 8 || self.hidden.iter().any(|&h| h == 0 || h > 8192) {
            return bad("hidden", "at most 8 layers of 1..=8192 units");
        }
        if !(self.lr > 0.0 && self.lr <= 1.0) {
            return bad("lr", "must be in (0, 1]");
        }
        if !(1..=65_536).contains(&self.batch_size) {
            return bad("batch_size", "must be 1..=65536");
        }
        if !(self.gamma >= 0.0 && self.gamma <= 1.0) {
            return bad("gamma", "must be in [0, 1]");
        }
        if self.replay_capacity == 0 || self.replay_capacity > 100_000_000 {
            return bad("replay_capacity", "must be 1..=100000000 transitions");
        }
        if self.learning_starts > self.replay_capacity {
            return bad("learning_starts", "must not exceed replay_capacity");
        }
        if self.batch_size > self.replay_capacity {
            return bad("batch_size", "must not exceed replay_capacity");
        }
        if self.train_every == 0 {
            return bad("train_every", "must be at least 1");
        }
        if self.target_update_period == 0 {
            return bad("target_update_period", "must be at least 1");
        }
        if !(self.target_tau > 0.0 && self.target_tau <= 1.0) {
            return bad("target_tau", "must be in (0, 1]");
        }
        if !(self.huber_delta > 0.0 && self.huber_delta.is_finite()) {
            return bad("huber_delta", "must be positive");
        }
        if let Some(c) = self.grad_clip_norm {
            if !(c > 0.0 && c.is_finite()) {
                return bad(
                    "grad_clip_norm",
                    "must be positive (or null for no clipping)",
                );
            }
        }
        let e = &self.epsilon;
        if !((0.0..=1.0).contains(&e.start) && (0.0..=1.0).contains(&e.end)) {
            return bad("epsilon", "start and end must be in [0, 1]");
        }
        Ok(())
    }

    /// Layer sizes of the Q-network for `state_dim` inputs and `n_actions`
    /// outputs.
    pub fn layer_sizes(&self, state_dim: usize, n_actions: usize) -> Vec<usize> {
        let mut s = vec![state_dim];
        s.extend_from_slice(&self.hidden);
        s.push(n_actions);
        s
    }

    /// The settings of one Q-learning update.
    pub fn update_settings(&self) -> UpdateSettings {
        UpdateSettings {
            gamma: self.gamma,
            double_dqn: self.double_dqn,
            huber_delta: self.huber_delta,
            grad_clip_norm: self.grad_clip_norm,
            target_update_period: self.target_update_period,
            target_tau: self.target_tau,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_errors_name_the_field() {
        let c = DqnConfig::default();
        c.validate("hdqn.meta").unwrap();
        assert_eq!((c.lr, c.batch_size), (1e-4, 128));
        let e = DqnConfig {
            gamma: 1.5,
            ..c.clone()
        }
        .validate("hdqn.meta")
        .unwrap_err();
        assert!(
            matches!(e, LearnError::Config { ref field, .. } if field == "hdqn.meta.gamma"),
            "{e}"
        );
        let e = DqnConfig {
            grad_clip_norm: Some(0.0),
            ..c.clone()
        }
        .validate("")
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "grad_clip_norm: must be positive (or null for no clipping)"
        );
        let err = serde_json::from_str::<DqnConfig>(r#"{"lr": 0.001, "bogus": 1}"#).unwrap_err();
        assert!(err.to_string().contains("bogus"), "{err}");
        let partial: DqnConfig =
            serde_json::from_str(r#"{"lr": 0.001, "grad_clip_norm": null}"#).unwrap();
        assert_eq!(
            (partial.lr, partial.grad_clip_norm, partial.batch_size),
            (0.001, None, 128)
        );
        assert_eq!(c.layer_sizes(64, 7), vec![64, 256, 256, 7]);
    }
}
