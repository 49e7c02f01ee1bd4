//! One Q-network with its target copy and Adam state, and the Q-learning
//! update of a batch (Mnih et al. 2015; SMDP form for options, Sutton et
//! al. 1999, as h-DQN's meta-controller uses):
//!
//! `y = r + gamma^k * (1 - done) * max_{a' valid} Q_target(s', a')`
//!
//! or, with Double DQN (van Hasselt et al. 2016),
//! `y = r + gamma^k * (1 - done) * Q_target(s', argmax_{a' valid} Q(s', a'))`;
//! a next state with no valid action bootstraps 0 (as if terminal). The
//! loss is the batch mean of `huber(Q(s, a) - y)`; the gradient flows only
//! through `Q(s, a)` of the taken action.

use super::mlp::Mlp;
use super::replay::Batch;
use super::schedule::greedy;
use crate::nn::{Adam, AdamConfig, ParamStore};
use rand::Rng;

/// Settings of [`QNet::update`] (see [`crate::rl::DqnConfig`] for their
/// meaning and defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateSettings {
    /// Discount per primitive step.
    pub gamma: f32,
    /// Double-DQN target.
    pub double_dqn: bool,
    /// Huber threshold on the TD error.
    pub huber_delta: f32,
    /// Global L2 gradient norm limit; `None` = off.
    pub grad_clip_norm: Option<f32>,
    /// Updates between target updates.
    pub target_update_period: u64,
    /// Target update weight (1 = hard copy).
    pub target_tau: f32,
}

/// What one update measured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateStats {
    /// Mean Huber loss over the batch (before the step).
    pub loss: f32,
    /// Mean `|Q(s, a) - y|` over the batch (before the step).
    pub mean_abs_td: f32,
    /// Mean `Q(s, a)` of the taken actions (before the step).
    pub mean_q: f32,
    /// Global L2 norm of the gradient before clipping.
    pub grad_norm: f32,
}

/// Huber loss of a residual `x` with threshold `delta`.
pub fn huber(x: f32, delta: f32) -> f32 {
    let a = x.abs();
    if a <= delta {
        0.5 * x * x
    } else {
        delta * (a - 0.5 * delta)
    }
}

/// Online network, target network, optimiser state.
#[derive(Debug, Clone)]
pub struct QNet {
    /// Architecture.
    pub mlp: Mlp,
    /// Online parameters (tensors `q.fc{i}.weight` / `.bias`).
    pub online: ParamStore,
    /// Target parameters, laid out like `online.data`.
    pub target: Vec<f32>,
    /// Adam state of the online parameters.
    pub adam: Adam,
    /// Gradient updates made.
    pub updates: u64,
    grads: Vec<f32>,
}

impl QNet {
    /// A fresh network of layer sizes `sizes` (input, hidden..., actions),
    /// initialised from `rng`; the target starts as a copy.
    pub fn new<R: Rng + ?Sized>(sizes: &[usize], lr: f32, rng: &mut R) -> Self {
        let mut online = ParamStore::new();
        let mlp = Mlp::new(&mut online, "q", sizes, rng);
        let n = online.len();
        Self {
            mlp,
            target: online.data.clone(),
            adam: Adam::new(
                AdamConfig {
                    lr,
                    ..Default::default()
                },
                n,
            ),
            online,
            updates: 0,
            grads: vec![0.0; n],
        }
    }

    /// Online Q-values, `rows x n_actions`, of `states` (`rows x state_dim`).
    pub fn q_values(&self, states: &[f32], rows: usize) -> Vec<f32> {
        self.mlp.forward(&self.online.data, states, rows)
    }

    /// Target-network Q-values of `states`.
    pub fn target_q_values(&self, states: &[f32], rows: usize) -> Vec<f32> {
        self.mlp.forward(&self.target, states, rows)
    }

    /// The TD targets `y` of `batch` (see the module documentation).
    pub fn targets(&self, batch: &Batch, s: &UpdateSettings) -> Vec<f32> {
        let (b, a) = (batch.rows, self.mlp.outputs());
        assert_eq!(batch.n_actions, a, "QNet: batch action count");
        assert_eq!(batch.next_masks.len(), b * a, "QNet: batch masks");
        let qt = self.target_q_values(&batch.next_states, b);
        let qo = s.double_dqn.then(|| self.q_values(&batch.next_states, b));
        (0..b)
            .map(|i| {
                if batch.dones[i] {
                    return batch.rewards[i];
                }
                let mask = Some(&batch.next_masks[i * a..(i + 1) * a]);
                let row_t = &qt[i * a..(i + 1) * a];
                let pick = match &qo {
                    Some(qo) => greedy(&qo[i * a..(i + 1) * a], mask),
                    None => greedy(row_t, mask),
                };
                let v = pick.map_or(0.0, |j| row_t[j] as f64);
                let disc = (s.gamma as f64).powi(batch.steps[i].min(i32::MAX as u32) as i32);
                (batch.rewards[i] as f64 + disc * v) as f32
            })
            .collect()
    }

    /// One gradient step on `batch`: Huber loss on the taken actions,
    /// gradient clipping, Adam, and the target update when due.
    pub fn update(&mut self, batch: &Batch, s: &UpdateSettings) -> UpdateStats {
        let (b, a) = (batch.rows, self.mlp.outputs());
        assert!(b > 0, "QNet::update: empty batch");
        assert_eq!(
            batch.states.len(),
            b * self.mlp.inputs(),
            "QNet: batch states"
        );
        let y = self.targets(batch, s);
        let cache = self.mlp.forward_cached(&self.online.data, &batch.states, b);
        let q = cache.output();
        let mut dq = vec![0.0f32; b * a];
        let (mut loss, mut abs_td, mut sum_q) = (0.0f64, 0.0f64, 0.0f64);
        let inv_b = 1.0 / b as f32;
        for (i, (&act, &yi)) in batch.actions.iter().zip(&y).enumerate() {
            let j = i * a + act;
            let td = q[j] - yi;
            loss += huber(td, s.huber_delta) as f64;
            abs_td += td.abs() as f64;
            sum_q += q[j] as f64;
            dq[j] = td.clamp(-s.huber_delta, s.huber_delta) * inv_b;
        }
        self.grads.fill(0.0);
        self.mlp
            .backward(&self.online.data, &mut self.grads, &cache, &dq);
        let norm = self
            .grads
            .iter()
            .map(|&g| g as f64 * g as f64)
            .sum::<f64>()
            .sqrt();
        if let Some(c) = s.grad_clip_norm {
            if norm > c as f64 {
                let k = (c as f64 / norm) as f32;
                self.grads.iter_mut().for_each(|g| *g *= k);
            }
        }
        self.adam.step(&mut self.online.data, &self.grads);
        self.updates += 1;
        if self.updates.is_multiple_of(s.target_update_period.max(1)) {
            self.update_target(s.target_tau);
        }
        UpdateStats {
            loss: (loss / b as f64) as f32,
            mean_abs_td: (abs_td / b as f64) as f32,
            mean_q: (sum_q / b as f64) as f32,
            grad_norm: norm as f32,
        }
    }

    /// `target <- tau * online + (1 - tau) * target` (`tau >= 1`: exact copy).
    pub fn update_target(&mut self, tau: f32) {
        if tau >= 1.0 {
            self.target.copy_from_slice(&self.online.data);
        } else {
            for (t, &o) in self.target.iter_mut().zip(&self.online.data) {
                *t = tau * o + (1.0 - tau) * *t;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::replay::Transition;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn settings() -> UpdateSettings {
        UpdateSettings {
            gamma: 0.9,
            double_dqn: false,
            huber_delta: 1.0,
            grad_clip_norm: None,
            target_update_period: 1_000_000,
            target_tau: 1.0,
        }
    }

    #[test]
    fn targets_follow_discount_exponent_masks_and_done() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let net = QNet::new(&[3, 8, 3], 1e-3, &mut rng);
        let s1 = vec![0.2, -0.4, 0.9];
        let qt = net.target_q_values(&s1, 1);
        let ts = [
            Transition::new(s1.clone(), 0, 0.5, s1.clone(), false),
            Transition::new(s1.clone(), 1, 0.5, s1.clone(), false).with_steps(3),
            Transition::new(s1.clone(), 2, 0.5, s1.clone(), true),
            Transition::new(s1.clone(), 0, 0.5, s1.clone(), false)
                .with_next_mask(vec![true, false, false]),
            Transition::new(s1.clone(), 0, 0.5, s1.clone(), false).with_next_mask(vec![false; 3]),
        ];
        let y = net.targets(&Batch::from_transitions(&ts, 3, 3), &settings());
        let max = qt.iter().cloned().fold(f32::MIN, f32::max);
        assert!((y[0] - (0.5 + 0.9 * max)).abs() < 1e-6);
        assert!((y[1] - (0.5 + 0.729 * max)).abs() < 1e-6);
        assert_eq!(y[2], 0.5);
        assert!((y[3] - (0.5 + 0.9 * qt[0])).abs() < 1e-6);
        assert_eq!(y[4], 0.5);
    }

    #[test]
    fn huber_gradient_and_loss_match_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut net = QNet::new(&[4, 6, 2], 1e-3, &mut rng);
        let ts: Vec<Transition> = (0..6)
            .map(|i| {
                let s: Vec<f32> = (0..4).map(|j| ((i * 4 + j) as f32 * 0.7).sin()).collect();
                Transition::new(s.clone(), i % 2, (i as f32 - 2.0) * 1.5, s, i == 5)
            })
            .collect();
        let b = Batch::from_transitions(&ts, 4, 2);
        let st = settings();
        let y = net.targets(&b, &st);
        let loss = |p: &[f32]| -> f64 {
            let q = net.mlp.forward(p, &b.states, 6);
            (0..6)
                .map(|i| huber(q[i * 2 + b.actions[i]] - y[i], 1.0) as f64)
                .sum::<f64>()
                / 6.0
        };
        // Recover the gradient from a plain SGD-like probe: run update with
        // a copy and read the scratch gradient.
        let mut probe = net.clone();
        let stats = probe.update(&b, &st);
        assert!((stats.loss as f64 - loss(&net.online.data)).abs() < 1e-5);
        let g = probe.grads.clone();
        let eps = 1e-3f32;
        for i in (0..net.online.len()).step_by(2) {
            let mut p = net.online.data.clone();
            p[i] += eps;
            let up = loss(&p);
            p[i] -= 2.0 * eps;
            let dn = loss(&p);
            let num = (up - dn) / (2.0 * eps as f64);
            let err = (num - g[i] as f64).abs() / (num.abs() + g[i].abs() as f64 + 1e-2);
            assert!(err < 0.02, "param {i}: numeric {num} analytic {}", g[i]);
        }
        // Clipping bounds the applied gradient; Polyak moves the target part way.
        net.grads.fill(0.0);
        let clipped = UpdateSettings {
            grad_clip_norm: Some(1e-3),
            ..st
        };
        let s2 = net.update(&b, &clipped);
        let n2: f64 = net
            .grads
            .iter()
            .map(|&g| (g as f64).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            s2.grad_norm > 1e-3 && (n2 - 1e-3).abs() < 1e-6,
            "{} {n2}",
            s2.grad_norm
        );
        let before = net.target.clone();
        net.update_target(0.5);
        let i = 0;
        assert!((net.target[i] - 0.5 * (before[i] + net.online.data[i])).abs() < 1e-7);
    }
}
