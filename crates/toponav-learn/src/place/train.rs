//! Triplet training of the place descriptor (the held-out metric,
//! [`recall_at_1`], lives in `recall.rs`). Per-triplet gradients are computed in parallel (rayon) and
//! summed in triplet order, so the weights do not depend on the thread
//! count.

use super::mining::Miner;
use super::net::{PlaceNet, PlaceNetConfig};
pub use super::recall::recall_at_1;
use super::recall::{recall_refs, split_val};
use crate::error::LearnError;
use crate::nn::{Adam, AdamConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Held-out recall@1 of [`train_place`]: the retrieved place must lie
/// within this of the query, metres.
pub const VAL_RADIUS_M: f64 = 2.0;

/// Held-out recall@1 of [`train_place`]: a query counts only if some
/// database sample within [`VAL_RADIUS_M`] has a heading within this,
/// radians.
pub const VAL_HEADING_RAD: f64 = 0.6;

/// One camera frame of a recorded tour.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaceSample {
    /// Which recorded tour it comes from (unique across worlds).
    pub tour: usize,
    /// Which world; samples of different tours of one world are comparable
    /// (positives and negatives are drawn within a world only).
    pub world: usize,
    /// Position, world frame, metres.
    pub x_m: f64,
    /// Position, world frame, metres.
    pub y_m: f64,
    /// Camera heading, world frame, radians.
    pub heading_rad: f64,
    /// Time along its tour, seconds.
    pub time_s: f64,
    /// RGB8 row-major at the net's input size
    /// (`input_width * input_height * 3` bytes; see
    /// [`super::downsample_rgb`]).
    pub image: Vec<u8>,
}

/// Training settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlaceTrainConfig {
    /// Passes (each of `triplets_per_epoch` fresh triplets).
    pub epochs: usize,
    /// Triplets drawn per epoch.
    pub triplets_per_epoch: usize,
    /// Triplets per Adam step.
    pub batch: usize,
    /// Adam's learning rate.
    pub learning_rate: f32,
    /// Triplet margin on squared L2 distances between unit descriptors.
    pub margin: f32,
    /// A positive lies within this of the anchor, metres.
    pub positive_radius_m: f64,
    /// ... with a heading within this of the anchor's, radians (a 90 degree
    /// camera: the same place means near and looking the same way).
    pub positive_heading_rad: f64,
    /// ... and comes from another tour or lies at least this far from the
    /// anchor in time, seconds (not just the next near-identical frame).
    pub positive_min_time_s: f64,
    /// A negative lies in the anchor's world at least this far away, metres.
    pub negative_radius_m: f64,
    /// Seed of the initialisation and of the triplet draws.
    pub seed: u64,
}

impl Default for PlaceTrainConfig {
    fn default() -> Self {
        Self {
            epochs: 15,
            triplets_per_epoch: 20_000,
            batch: 32,
            learning_rate: 1e-3,
            margin: 0.3,
            positive_radius_m: 1.0,
            positive_heading_rad: 0.6,
            positive_min_time_s: 5.0,
            negative_radius_m: 6.0,
            seed: 0,
        }
    }
}

impl PlaceTrainConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), LearnError> {
        let bad = |f: &str, m: &str| LearnError::Config {
            field: format!("place.train.{f}"),
            message: m.into(),
        };
        let within = |v: f64, lo: f64, hi: f64| v.is_finite() && v > lo && v <= hi;
        if !(1..=10_000).contains(&self.epochs) {
            return Err(bad("epochs", "must be in 1..=10000"));
        }
        if !(1..=10_000_000).contains(&self.triplets_per_epoch) {
            return Err(bad("triplets_per_epoch", "must be in 1..=10000000"));
        }
        if !(1..=65_536).contains(&self.batch) {
            return Err(bad("batch", "must be in 1..=65536"));
        }
        if !within(self.learning_rate as f64, 0.0, 1.0) {
            return Err(bad("learning_rate", "must be in (0, 1]"));
        }
        if !within(self.margin as f64, 0.0, 4.0) {
            return Err(bad("margin", "must be in (0, 4] (squared unit distances)"));
        }
        if !within(self.positive_radius_m, 0.0, 1e4) {
            return Err(bad("positive_radius_m", "must be in (0, 10000] metres"));
        }
        if !within(self.positive_heading_rad, 0.0, std::f64::consts::PI) {
            return Err(bad("positive_heading_rad", "must be in (0, pi] radians"));
        }
        if !(self.positive_min_time_s.is_finite()
            && (0.0..=1e6).contains(&self.positive_min_time_s))
        {
            return Err(bad("positive_min_time_s", "must be in [0, 1e6] seconds"));
        }
        if !within(self.negative_radius_m, 0.0, 1e5)
            || self.negative_radius_m < self.positive_radius_m
        {
            return Err(bad(
                "negative_radius_m",
                "must be in [positive_radius_m, 100000] metres",
            ));
        }
        Ok(())
    }
}

/// One epoch's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlaceEpochLog {
    /// Epoch, from 1.
    pub epoch: usize,
    /// Mean triplet loss over the epoch's triplets (squared unit distances).
    pub train_loss: f64,
    /// Held-out recall@1 after the epoch (a fraction; NaN without queries).
    pub val_recall_at_1: f64,
    /// Fraction of the epoch's triplets with a non-zero loss.
    pub active_fraction: f64,
}

/// What [`train_place`] returns.
#[derive(Debug, Clone)]
pub struct TrainedPlace {
    /// The network of the best epoch, its held-out recall in its
    /// configuration.
    pub net: PlaceNet,
    /// Every epoch's figures.
    pub log: Vec<PlaceEpochLog>,
    /// The epoch whose network is kept, from 1.
    pub best_epoch: usize,
}

/// Refuses samples the net cannot use; errors name `set[i].field`.
fn check_samples(
    set: &str,
    samples: &[PlaceSample],
    cfg: &PlaceNetConfig,
) -> Result<(), LearnError> {
    if samples.len() > u32::MAX as usize {
        return Err(LearnError::Config {
            field: format!("place.{set}"),
            message: format!("{} samples, at most {}", samples.len(), u32::MAX),
        });
    }
    for (i, s) in samples.iter().enumerate() {
        let bad = |f: &str, message: String| LearnError::Config {
            field: format!("place.{set}[{i}].{f}"),
            message,
        };
        if s.image.len() != cfg.input_bytes() {
            let (w, h) = (cfg.input_width, cfg.input_height);
            let m = format!(
                "{} bytes, expected {w} x {h} x 3 = {}",
                s.image.len(),
                cfg.input_bytes()
            );
            return Err(bad("image", m));
        }
        for (f, v, cap) in [
            ("x_m", s.x_m, 1e7),
            ("y_m", s.y_m, 1e7),
            ("heading_rad", s.heading_rad, 1e3),
        ] {
            if !(v.is_finite() && v.abs() <= cap) {
                return Err(bad(f, format!("{v}: must be finite, within +-{cap}")));
            }
        }
        if !s.time_s.is_finite() {
            return Err(bad("time_s", format!("{}: must be finite", s.time_s)));
        }
    }
    Ok(())
}

/// Up to `count` triplets; stops early after [`MAX_FAILED_DRAWS`] failed
/// draws in a row (a set whose anchors mostly have no negative).
fn draw_triplets(
    miner: &Miner,
    train: &[PlaceSample],
    count: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<(usize, usize, usize)> {
    let mut out = Vec::with_capacity(count);
    let mut failed = 0;
    while out.len() < count && failed < MAX_FAILED_DRAWS {
        match miner.draw(train, rng) {
            Some(tr) => {
                out.push(tr);
                failed = 0;
            }
            None => failed += 1,
        }
    }
    out
}

/// Failed triplet draws in a row after which an epoch stops drawing.
const MAX_FAILED_DRAWS: usize = 16;

/// Loss and (when non-zero) parameter gradient of one triplet.
fn triplet_grad(
    net: &PlaceNet,
    s: &[PlaceSample],
    (a, p, n): (usize, usize, usize),
    margin: f32,
) -> (f32, Option<Vec<f32>>) {
    let params = &net.store.data;
    let (Some(fa), Some(fp), Some(fn_)) = (
        net.forward(params, &s[a].image),
        net.forward(params, &s[p].image),
        net.forward(params, &s[n].image),
    ) else {
        return (0.0, None);
    };
    let d2 = |x: &[f32], y: &[f32]| x.iter().zip(y).map(|(u, v)| (u - v) * (u - v)).sum::<f32>();
    let loss = d2(&fa.desc, &fp.desc) - d2(&fa.desc, &fn_.desc) + margin;
    if loss <= 0.0 {
        return (0.0, None);
    }
    let two_diff = |x: &[f32], y: &[f32]| -> Vec<f32> {
        x.iter().zip(y).map(|(u, v)| 2.0 * (u - v)).collect()
    };
    let mut g = net.store.zeros();
    net.backward(params, &mut g, &fa, &two_diff(&fn_.desc, &fp.desc));
    net.backward(params, &mut g, &fp, &two_diff(&fp.desc, &fa.desc));
    net.backward(params, &mut g, &fn_, &two_diff(&fa.desc, &fn_.desc));
    (loss, Some(g))
}

/// One epoch of Adam steps over `triplets`; returns (loss sum, active).
fn run_epoch(
    net: &mut PlaceNet,
    adam: &mut Adam,
    s: &[PlaceSample],
    triplets: &[(usize, usize, usize)],
    t: &PlaceTrainConfig,
) -> (f64, usize) {
    let (mut loss, mut active) = (0.0f64, 0usize);
    let mut grad = net.store.zeros();
    for batch in triplets.chunks(t.batch) {
        let net_ref = &*net;
        let results: Vec<(f32, Option<Vec<f32>>)> = batch
            .par_iter()
            .map(|&tr| triplet_grad(net_ref, s, tr, t.margin))
            .collect();
        grad.fill(0.0);
        let k = 1.0 / batch.len() as f32;
        for (l, g) in &results {
            loss += *l as f64;
            if let Some(g) = g {
                active += 1;
                for (a, b) in grad.iter_mut().zip(g) {
                    *a += b * k;
                }
            }
        }
        adam.step(&mut net.store.data, &grad);
    }
    (loss, active)
}

/// Trains a network of `cfg` on `train` with triplets (see
/// [`PlaceTrainConfig`]), scoring recall@1 on `val` after every epoch
/// (per world, the smallest-index tour is the database, the others are
/// queries; radius [`VAL_RADIUS_M`], heading [`VAL_HEADING_RAD`]); keeps
/// the network of the epoch with the best held-out recall (the last one if
/// `val` gives no query). `on_epoch` sees each epoch's figures as they
/// come. Errors if a sample does not fit the net or no triplet exists.
pub fn train_place(
    cfg: PlaceNetConfig,
    t: &PlaceTrainConfig,
    train: &[PlaceSample],
    val: &[PlaceSample],
    mut on_epoch: impl FnMut(&PlaceEpochLog),
) -> Result<TrainedPlace, LearnError> {
    t.validate()?;
    let mut net = PlaceNet::new(cfg, t.seed)?;
    check_samples("train", train, &net.cfg)?;
    check_samples("val", val, &net.cfg)?;
    let miner = Miner::new(train, t);
    let no_triplet = || LearnError::Config {
        field: "place.train".into(),
        message: format!(
            "{} samples but no triplet: no sample has a positive (same world, within \
             positive_radius_m and positive_heading_rad, another tour or positive_min_time_s \
             away) and a negative (negative_radius_m away)",
            train.len()
        ),
    };
    let (db, queries) = split_val(val);
    let mut adam = Adam::new(
        AdamConfig {
            lr: t.learning_rate,
            ..AdamConfig::default()
        },
        net.store.len(),
    );
    let mut rng = ChaCha8Rng::seed_from_u64(t.seed ^ 0x91ACE);
    let mut log = Vec::with_capacity(t.epochs);
    let mut best: Option<(f64, usize, PlaceNet)> = None;
    for epoch in 1..=t.epochs {
        let triplets = draw_triplets(&miner, train, t.triplets_per_epoch, &mut rng);
        if triplets.is_empty() {
            return Err(no_triplet());
        }
        let (loss, active) = run_epoch(&mut net, &mut adam, train, &triplets, t);
        let (recall, _) = recall_refs(&net, &db, &queries, VAL_RADIUS_M, VAL_HEADING_RAD);
        let entry = PlaceEpochLog {
            epoch,
            train_loss: loss / triplets.len() as f64,
            val_recall_at_1: recall,
            active_fraction: active as f64 / triplets.len() as f64,
        };
        on_epoch(&entry);
        log.push(entry);
        if recall.is_nan() || best.as_ref().is_none_or(|(b, ..)| recall > *b) {
            let mut kept = net.clone();
            kept.cfg.val_recall_at_1 = recall;
            best = Some((recall, epoch, kept));
        }
    }
    let (_, best_epoch, net) = best.ok_or_else(no_triplet)?;
    Ok(TrainedPlace {
        net,
        log,
        best_epoch,
    })
}
