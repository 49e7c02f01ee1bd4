//! Supervised training of the temporal-distance network: mean squared
//! error on the target (a fraction of the horizon), Adam, shuffled
//! mini-batches; the epoch with the lowest held-out error is kept.

use super::net::{DistanceNet, DistanceNetConfig};
use super::pairs::PairSet;
use crate::error::LearnError;
use crate::nn::{Adam, AdamConfig};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Training settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DistanceTrainConfig {
    /// Passes over the training pairs.
    pub epochs: usize,
    /// Pairs per update.
    pub batch: usize,
    /// Adam's learning rate.
    pub lr: f32,
    /// Seed of the initialisation and the shuffles.
    pub seed: u64,
}

impl Default for DistanceTrainConfig {
    fn default() -> Self {
        Self {
            epochs: 20,
            batch: 256,
            lr: 1e-3,
            seed: 0,
        }
    }
}

impl DistanceTrainConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), LearnError> {
        let bad = |f: &str, m: &str| LearnError::Config {
            field: format!("distance.{f}"),
            message: m.into(),
        };
        if !(1..=10_000).contains(&self.epochs) {
            return Err(bad("epochs", "must be in 1..=10000"));
        }
        if !(1..=65_536).contains(&self.batch) {
            return Err(bad("batch", "must be in 1..=65536"));
        }
        if !(self.lr.is_finite() && self.lr > 0.0 && self.lr <= 1.0) {
            return Err(bad("lr", "must be in (0, 1]"));
        }
        Ok(())
    }
}

/// One epoch's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EpochLog {
    /// Epoch, from 1.
    pub epoch: usize,
    /// Mean training loss (squared error in horizon fractions).
    pub train_mse: f64,
    /// Held-out RMSE of the pairs with poses, seconds.
    pub val_rmse_pose_s: f64,
    /// Held-out RMSE of the appearance-only pairs, seconds.
    pub val_rmse_appearance_s: f64,
}

/// Held-out RMSE (seconds) of `net` on `set`: (with poses, appearance only).
pub fn rmse_s(net: &DistanceNet, set: &PairSet) -> (f64, f64) {
    let mut se = [0.0f64; 2];
    let mut n = [0usize; 2];
    let rows = 4096;
    for start in (0..set.len()).step_by(rows) {
        let k = rows.min(set.len() - start);
        let x = &set.x[start * set.inputs..(start + k) * set.inputs];
        let y = net.forward(x, k);
        for (i, &p) in y.iter().enumerate() {
            let r = start + i;
            let kind = usize::from(!set.pose_known[r]);
            let err = (p.clamp(0.0, 1.0) - set.y[r]) as f64 * net.cfg.horizon_s;
            se[kind] += err * err;
            n[kind] += 1;
        }
    }
    let f = |k: usize| {
        if n[k] == 0 {
            f64::NAN
        } else {
            (se[k] / n[k] as f64).sqrt()
        }
    };
    (f(0), f(1))
}

/// What [`train_distance`] returns.
#[derive(Debug, Clone)]
pub struct TrainedDistance {
    /// The network of the best epoch, its held-out errors in its
    /// configuration.
    pub net: DistanceNet,
    /// Every epoch's figures.
    pub log: Vec<EpochLog>,
    /// The epoch whose network is kept, from 1.
    pub best_epoch: usize,
}

/// Trains a network of `net_cfg` on `train`, scoring every epoch on `val`;
/// keeps the network of the best epoch (lowest mean of the two held-out
/// errors). `on_epoch` sees each epoch's figures as they come.
pub fn train_distance(
    net_cfg: DistanceNetConfig,
    tc: &DistanceTrainConfig,
    train: &PairSet,
    val: &PairSet,
    mut on_epoch: impl FnMut(&EpochLog),
) -> Result<TrainedDistance, LearnError> {
    tc.validate()?;
    let mut net = DistanceNet::new(net_cfg, tc.seed)?;
    if train.is_empty() || train.inputs != net.inputs() {
        return Err(LearnError::Config {
            field: "distance.train".into(),
            message: format!(
                "{} training pairs of {} inputs; the model needs at least one of {}",
                train.len(),
                train.inputs,
                net.inputs()
            ),
        });
    }
    let mut adam = Adam::new(
        AdamConfig {
            lr: tc.lr,
            ..AdamConfig::default()
        },
        net.store.len(),
    );
    let mut rng = ChaCha8Rng::seed_from_u64(tc.seed ^ 0xD157);
    let mut order: Vec<usize> = (0..train.len()).collect();
    let mut log = Vec::new();
    let mut best: Option<(f64, usize, DistanceNet)> = None;
    let n = train.inputs;
    for epoch in 1..=tc.epochs {
        order.shuffle(&mut rng);
        let mut sum = 0.0f64;
        for chunk in order.chunks(tc.batch) {
            let mut x = Vec::with_capacity(chunk.len() * n);
            for &r in chunk {
                x.extend_from_slice(&train.x[r * n..(r + 1) * n]);
            }
            let cache = net.mlp.forward_cached(&net.store.data, &x, chunk.len());
            let scale = 2.0 / chunk.len() as f32;
            let dout: Vec<f32> = cache
                .output()
                .iter()
                .zip(chunk)
                .map(|(&p, &r)| {
                    let e = p - train.y[r];
                    sum += (e * e) as f64;
                    scale * e
                })
                .collect();
            let mut grads = net.store.zeros();
            net.mlp.backward(&net.store.data, &mut grads, &cache, &dout);
            adam.step(&mut net.store.data, &grads);
        }
        let (p, a) = rmse_s(&net, val);
        let entry = EpochLog {
            epoch,
            train_mse: sum / train.len() as f64,
            val_rmse_pose_s: p,
            val_rmse_appearance_s: a,
        };
        on_epoch(&entry);
        log.push(entry);
        let score = if a.is_nan() { p } else { 0.5 * (p + a) };
        if best.as_ref().is_none_or(|(s, ..)| score < *s || s.is_nan()) {
            let mut kept = net.clone();
            kept.cfg.rmse_pose_s = p;
            kept.cfg.rmse_appearance_s = a;
            best = Some((score, epoch, kept));
        }
    }
    let (_, best_epoch, net) = best.expect("at least one epoch");
    Ok(TrainedDistance {
        net,
        log,
        best_epoch,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distance::pairs::PairSampling;
    use toponav_core::Pose2;
    use toponav_nav::experience::{PlaceDescriptor, PlaceNode, TemporalDistance};

    /// A tour along a zig-zag at 1 m/s whose ring key encodes where the
    /// robot is (so appearance alone carries information too).
    fn tour(offset: f64) -> Vec<PlaceNode> {
        (0..120)
            .map(|k| {
                let t = k as f64;
                let x = (t % 40.0) - 20.0;
                let y = if (t as i64 / 40) % 2 == 0 { 0.0 } else { 8.0 } + offset;
                let mut ring = vec![0f32; toponav_nav::experience::RINGS + 1];
                let bin = (((x + 20.0) / 40.0 * 8.0) as usize).min(8);
                ring[bin] = 1.0;
                PlaceNode {
                    pose: Pose2::new(x, y, 0.0),
                    descriptor: PlaceDescriptor {
                        ring,
                        feature: Vec::new(),
                        code: Vec::new(),
                    },
                    time_s: t,
                }
            })
            .collect()
    }

    #[test]
    fn learning_lowers_the_held_out_error_and_orders_distances() {
        let s = PairSampling {
            horizon_s: 10.0,
            negative_radius_m: 5.0,
            max_pairs_per_tour: 100_000,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut tr, mut va) = (PairSet::new(0), PairSet::new(0));
        for o in [0.0, 0.5, 1.0] {
            tr.add_tour(&tour(o), &s, 0, &|_, _| true, &mut rng);
        }
        va.add_tour(&tour(0.25), &s, 0, &|_, _| true, &mut rng);
        let cfg = DistanceNetConfig {
            feature_len: 0,
            hidden: vec![32, 32],
            horizon_s: 10.0,
            range_m: 10.0,
            rmse_pose_s: f64::NAN,
            rmse_appearance_s: f64::NAN,
        };
        let untrained = DistanceNet::new(cfg.clone(), 5).unwrap();
        let (before, _) = rmse_s(&untrained, &va);
        let tc = DistanceTrainConfig {
            epochs: 30,
            seed: 5,
            ..DistanceTrainConfig::default()
        };
        let TrainedDistance { net, log, .. } = train_distance(cfg, &tc, &tr, &va, |_| {}).unwrap();
        assert_eq!(log.len(), 30);
        let after = net.cfg.rmse_pose_s;
        assert!(after < 0.6 * before, "rmse {before} -> {after}");
        assert!(after < 2.0, "held-out rmse {after} s");
        // Farther along the tour is predicted farther in time.
        let p = tour(0.25);
        let t2 = net.predict(&p[0].pose, &p[0].descriptor, &p[2].pose, &p[2].descriptor);
        let t7 = net.predict(&p[0].pose, &p[0].descriptor, &p[7].pose, &p[7].descriptor);
        assert!(t7 > t2 + 2.0, "{t2} {t7}");
    }
}
