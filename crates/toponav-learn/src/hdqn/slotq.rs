//! The meta-controller's Q-network `Q^mu(s, g)`: one MLP shared by every
//! candidate slot, scoring `[global features of s, features of g]` to one
//! value, so the Q-value of a subgoal is a function of the state and the
//! subgoal (the paper's `Q^mu(s, g; theta^mu)`), the same for every slot:
//! what is learnt about one candidate carries over to candidates in other
//! slots (a slot-per-output network learns each slot's value from the
//! options that chose that slot only).
//!
//! The state vector is the meta-controller's
//! ([`super::features::meta_features`]): a global block then
//! `slots` blocks; the network sees `slots` rows per state. The update is
//! [`crate::rl::QNet::update`]'s (Huber loss, optional Double-DQN target,
//! SMDP discount `gamma^k`, next-state masks, gradient clipping, Adam,
//! target updates), with the gradient through the taken slot's row only.
//!
//! Storage reuses [`DqnLearner`]: its replay buffer (full state vectors,
//! one action per slot), counters, epsilon schedule and checkpoint format,
//! with its network replaced by the shared scorer (layer sizes
//! `[global + slot, hidden..., 1]`, tensors `q.fc{i}`). Only those parts of
//! the learner are used; its own acting and update functions, which
//! assume a slot-per-output network, are not.

use crate::error::LearnError;
use crate::rl::qnet::huber;
use crate::rl::{
    epsilon_greedy, greedy, Batch, DqnConfig, DqnLearner, QNet, Transition, UpdateStats,
};
use rand::Rng;
use std::path::Path;

/// The shared-scorer meta-controller (see the module documentation).
#[derive(Debug, Clone)]
pub struct SlotQ {
    /// Replay, counters, settings and the scorer network (`learner.net`).
    pub learner: DqnLearner,
    /// Global features per state.
    pub global: usize,
    /// Features per slot.
    pub slot: usize,
    /// Slots (candidates).
    pub slots: usize,
    grads: Vec<f32>,
    batch: Batch,
}

impl SlotQ {
    /// A fresh meta-controller; `cfg` validated by the caller.
    pub fn new<R: Rng + ?Sized>(
        cfg: DqnConfig,
        global: usize,
        slot: usize,
        slots: usize,
        rng: &mut R,
    ) -> Result<Self, LearnError> {
        let full = global + slots * slot;
        let mut learner = DqnLearner::new(cfg, full, slots, rng)?;
        learner.net = QNet::new(
            &learner.cfg.layer_sizes(global + slot, 1),
            learner.cfg.lr,
            rng,
        );
        let n = learner.net.online.len();
        Ok(Self {
            learner,
            global,
            slot,
            slots,
            grads: vec![0.0; n],
            batch: Batch::default(),
        })
    }

    /// Length of the full state vector.
    pub fn state_dim(&self) -> usize {
        self.global + self.slots * self.slot
    }

    /// The network's rows for `n` states: per state, one row
    /// `[global, slot k]` per slot.
    fn rows(&self, states: &[f32], n: usize) -> Vec<f32> {
        let (g, s, full) = (self.global, self.slot, self.state_dim());
        let mut out = Vec::with_capacity(n * self.slots * (g + s));
        for i in 0..n {
            let st = &states[i * full..(i + 1) * full];
            for k in 0..self.slots {
                out.extend_from_slice(&st[..g]);
                out.extend_from_slice(&st[g + k * s..g + (k + 1) * s]);
            }
        }
        out
    }

    /// Online Q-values of one state, one per slot.
    pub fn q_values(&self, state: &[f32]) -> Vec<f32> {
        assert_eq!(state.len(), self.state_dim(), "SlotQ: state length");
        let net = &self.learner.net;
        net.mlp
            .forward(&net.online.data, &self.rows(state, 1), self.slots)
    }

    /// Target-network Q-values of one state.
    pub fn target_q_values(&self, state: &[f32]) -> Vec<f32> {
        let net = &self.learner.net;
        net.mlp
            .forward(&net.target, &self.rows(state, 1), self.slots)
    }

    /// The valid slot of highest Q.
    pub fn greedy(&self, state: &[f32], mask: Option<&[bool]>) -> Option<usize> {
        greedy(&self.q_values(state), mask)
    }

    /// Epsilon-greedy with the schedule's epsilon (over options).
    pub fn act<R: Rng + ?Sized>(
        &self,
        state: &[f32],
        mask: Option<&[bool]>,
        rng: &mut R,
    ) -> Option<usize> {
        epsilon_greedy(&self.q_values(state), mask, self.epsilon(), rng)
    }

    /// The schedule's epsilon now.
    pub fn epsilon(&self) -> f32 {
        self.learner.epsilon()
    }

    /// Stores an option's transition.
    pub fn observe(&mut self, t: &Transition) {
        self.learner.observe(t);
    }

    /// Gradient updates made.
    pub fn updates(&self) -> u64 {
        self.learner.net.updates
    }

    /// Parameters of the scorer.
    pub fn param_count(&self) -> usize {
        self.learner.net.mlp.param_count()
    }

    /// One update if the replay is warm: a batch of `batch_size` sampled
    /// with `rng`.
    pub fn update<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Option<UpdateStats> {
        if !self.learner.warm() {
            return None;
        }
        let cfg = &self.learner.cfg;
        self.learner
            .replay
            .sample(cfg.batch_size, rng, &mut self.batch);
        let s = cfg.update_settings();
        let b = self.batch.rows;
        let (k, g, sl) = (self.slots, self.global, self.slot);
        let net = &self.learner.net;
        // Targets.
        let next_rows = self.rows(&self.batch.next_states, b);
        let qt = net.mlp.forward(&net.target, &next_rows, b * k);
        let qo = s
            .double_dqn
            .then(|| net.mlp.forward(&net.online.data, &next_rows, b * k));
        let y: Vec<f32> = (0..b)
            .map(|i| {
                if self.batch.dones[i] {
                    return self.batch.rewards[i];
                }
                let mask = Some(&self.batch.next_masks[i * k..(i + 1) * k]);
                let row_t = &qt[i * k..(i + 1) * k];
                let pick = match &qo {
                    Some(qo) => greedy(&qo[i * k..(i + 1) * k], mask),
                    None => greedy(row_t, mask),
                };
                let v = pick.map_or(0.0, |j| row_t[j] as f64);
                let disc = (s.gamma as f64).powi(self.batch.steps[i].min(i32::MAX as u32) as i32);
                (self.batch.rewards[i] as f64 + disc * v) as f32
            })
            .collect();
        // The taken slots' rows.
        let full = self.state_dim();
        let mut x = Vec::with_capacity(b * (g + sl));
        for i in 0..b {
            let st = &self.batch.states[i * full..(i + 1) * full];
            let a = self.batch.actions[i];
            x.extend_from_slice(&st[..g]);
            x.extend_from_slice(&st[g + a * sl..g + (a + 1) * sl]);
        }
        let cache = net.mlp.forward_cached(&net.online.data, &x, b);
        let q = cache.output();
        let mut dq = vec![0.0f32; b];
        let (mut loss, mut abs_td, mut sum_q) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..b {
            let td = q[i] - y[i];
            loss += huber(td, s.huber_delta) as f64;
            abs_td += td.abs() as f64;
            sum_q += q[i] as f64;
            dq[i] = td.clamp(-s.huber_delta, s.huber_delta) / b as f32;
        }
        self.grads.fill(0.0);
        net.mlp
            .backward(&net.online.data, &mut self.grads, &cache, &dq);
        let norm = self
            .grads
            .iter()
            .map(|&v| v as f64 * v as f64)
            .sum::<f64>()
            .sqrt();
        if let Some(c) = s.grad_clip_norm {
            if norm > c as f64 {
                let f = (c as f64 / norm) as f32;
                self.grads.iter_mut().for_each(|v| *v *= f);
            }
        }
        let net = &mut self.learner.net;
        net.adam.step(&mut net.online.data, &self.grads);
        net.updates += 1;
        if net.updates.is_multiple_of(s.target_update_period.max(1)) {
            net.update_target(s.target_tau);
        }
        Some(UpdateStats {
            loss: (loss / b as f64) as f32,
            mean_abs_td: (abs_td / b as f64) as f32,
            mean_q: (sum_q / b as f64) as f32,
            grad_norm: norm as f32,
        })
    }

    /// Writes the checkpoint ([`DqnLearner::save`]'s format).
    pub fn save(&self, path: &Path, with_replay: bool) -> Result<(), LearnError> {
        self.learner.save(path, with_replay)
    }

    /// Restores a checkpoint written by [`SlotQ::save`] (the scorer's
    /// tensors must fit, else [`LearnError::BadFile`] naming the tensor).
    pub fn load_into(&mut self, path: &Path) -> Result<(), LearnError> {
        self.learner.load_into(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn slots_share_the_scorer_and_updates_fit_targets() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let cfg = DqnConfig {
            hidden: vec![16],
            lr: 1e-2,
            batch_size: 8,
            learning_starts: 8,
            replay_capacity: 64,
            grad_clip_norm: None,
            ..DqnConfig::default()
        };
        let mut q = SlotQ::new(cfg, 2, 3, 4, &mut rng).unwrap();
        assert_eq!(q.state_dim(), 14);
        // Two slots with the same features get the same value.
        let mut s = vec![0.5, -0.2];
        for k in 0..4 {
            let f = if k == 1 || k == 3 {
                [1.0, 0.0, 2.0]
            } else {
                [k as f32, -1.0, 0.3]
            };
            s.extend_from_slice(&f);
        }
        let v = q.q_values(&s);
        assert_eq!(v.len(), 4);
        assert_eq!(v[1], v[3]);
        assert_ne!(v[0], v[1]);
        // Terminal transitions with reward 1 for slot 1: its value rises
        // toward 1, and so does slot 3's (same features).
        for _ in 0..16 {
            q.observe(&Transition::new(s.clone(), 1, 1.0, s.clone(), true));
        }
        for _ in 0..200 {
            q.update(&mut rng).unwrap();
        }
        let v = q.q_values(&s);
        assert!((v[1] - 1.0).abs() < 0.05 && v[1] == v[3], "{v:?}");
        assert_eq!(q.updates(), 200);
    }
}
