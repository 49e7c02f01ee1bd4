//! The reference learning speed reported by `toponav bench` as
//! `learn.updates_per_s.reference_mlp`: gradient updates per second of a
//! Q-network MLP 64-256-256-7 on batches of 128 (the paper's batch size),
//! Adam with lr 1e-4 (the paper's), Huber loss, gradient clipping at 10 and
//! the target-network forward on the next states, on the calling thread.

use super::config::DqnConfig;
use super::qnet::{QNet, UpdateSettings};
use super::replay::{Batch, Transition};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Input features of the reference network.
pub const REFERENCE_STATE_DIM: usize = 64;
/// Outputs (actions) of the reference network.
pub const REFERENCE_ACTIONS: usize = 7;

/// The reference network (default [`DqnConfig`]: hidden 256-256, lr 1e-4,
/// batch 128), one fixed random batch and the update settings, all from
/// `seed`.
pub fn reference_setup(seed: u64) -> (QNet, Batch, UpdateSettings) {
    let cfg = DqnConfig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let net = QNet::new(
        &cfg.layer_sizes(REFERENCE_STATE_DIM, REFERENCE_ACTIONS),
        cfg.lr,
        &mut rng,
    );
    let state = |rng: &mut ChaCha8Rng| -> Vec<f32> {
        (0..REFERENCE_STATE_DIM)
            .map(|_| rng.random_range(-1.0..1.0))
            .collect()
    };
    let ts: Vec<Transition> = (0..cfg.batch_size)
        .map(|_| {
            let s = state(&mut rng);
            let n = state(&mut rng);
            Transition::new(
                s,
                rng.random_range(0..REFERENCE_ACTIONS),
                rng.random_range(-1.0..1.0),
                n,
                rng.random_bool(0.05),
            )
        })
        .collect();
    let batch = Batch::from_transitions(&ts, REFERENCE_STATE_DIM, REFERENCE_ACTIONS);
    (net, batch, cfg.update_settings())
}

/// Runs `steps` (at least 1) reference updates after two warm-up updates
/// and returns updates per second (wall clock, this thread only).
pub fn reference_update_rate(steps: usize) -> f64 {
    let (mut net, batch, settings) = reference_setup(0);
    for _ in 0..2 {
        net.update(&batch, &settings);
    }
    let steps = steps.max(1);
    let t0 = Instant::now();
    let mut sink = 0.0f32;
    for _ in 0..steps {
        sink += net.update(&batch, &settings).loss;
    }
    let dt = t0.elapsed().as_secs_f64();
    std::hint::black_box(sink);
    steps as f64 / dt.max(1e-12)
}

#[cfg(test)]
mod tests {
    #[test]
    fn reports_a_positive_rate() {
        let r = super::reference_update_rate(3);
        assert!(r.is_finite() && r > 0.0, "{r}");
    }
}
