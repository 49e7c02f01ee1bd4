//! Training of the detector: mini-batches of images, per-image gradients in
//! parallel (rayon) summed in a fixed order (so the result does not depend
//! on the thread count), Adam with a cosine learning-rate decay, horizontal
//! flips, evaluation on a validation split after every epoch.

use super::embed::{contrastive, EmbedRow};
use super::metrics::{DetectionEval, DetectionSummary};
use super::model::{DetectorModel, LossParts};
use super::sample::{GtBox, LabeledImage, ScoredBox};
use super::step::TrainForward;
use super::windows::Sampling;
use crate::error::LearnError;
use crate::nn::{Adam, AdamConfig, FeatureMap};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Training settings (not in the paper, which trains on its own data).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Passes over the training images.
    pub epochs: usize,
    /// Images per gradient step.
    pub batch_size: usize,
    /// Adam; the learning rate decays by a cosine to `lr * final_lr_fraction`.
    pub adam: AdamConfig,
    /// Learning rate at the end, relative to `adam.lr`.
    pub final_lr_fraction: f32,
    /// Flip images left-right with probability 0.5.
    pub hflip: bool,
    /// Window sampling per image.
    pub per_image: usize,
    /// Shuffling, flips and window sampling seed.
    pub seed: u64,
    /// Weight of the landmark embedding loss ([`super::embed`]); 0 turns
    /// it off. Batches then hold images of few worlds (see `train_epoch`).
    pub embed_weight: f32,
    /// Margin of the embedding loss (distance of unit vectors, 0..2).
    pub embed_margin: f32,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            epochs: 12,
            batch_size: 16,
            adam: AdamConfig {
                lr: 1e-3,
                ..Default::default()
            },
            final_lr_fraction: 0.05,
            hflip: true,
            per_image: 64,
            seed: 0,
            embed_weight: 0.5,
            embed_margin: 1.0,
        }
    }
}

/// One epoch's figures (a row of the CSV log).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochRecord {
    /// Epoch, from 1.
    pub epoch: usize,
    /// Gradient steps so far.
    pub steps: u64,
    /// Learning rate at the end of the epoch.
    pub lr: f32,
    /// Mean classification loss over the epoch.
    pub train_cls: f64,
    /// Mean regression loss over the epoch.
    pub train_reg: f64,
    /// Mean embedding loss over the epoch.
    #[serde(default)]
    pub train_embed: f64,
    /// Validation average precision at IoU 0.5.
    pub val_ap: f32,
    /// Validation precision at the detector's score threshold.
    pub val_precision: f32,
    /// Validation recall at the detector's score threshold.
    pub val_recall: f32,
    /// Wall time of the epoch, seconds.
    pub seconds: f64,
    /// Validation re-identification accuracy (triplets).
    #[serde(default)]
    pub val_reid: f32,
}

/// The model, its optimiser and where training stands.
#[derive(Debug, Clone)]
pub struct DetectorTrainer {
    /// The model being trained.
    pub model: DetectorModel,
    /// Optimiser state.
    pub adam: Adam,
    /// Settings.
    pub cfg: TrainConfig,
    /// Epochs completed.
    pub epoch: usize,
    /// History, one record per epoch.
    pub history: Vec<EpochRecord>,
}

/// A mirrored copy of an image and its boxes.
pub fn hflip(img: &LabeledImage) -> LabeledImage {
    let (w, h) = (img.width as usize, img.height as usize);
    let mut rgb = img.rgb.clone();
    for y in 0..h {
        for x in 0..w {
            let (s, d) = ((y * w + x) * 3, (y * w + (w - 1 - x)) * 3);
            rgb[d..d + 3].copy_from_slice(&img.rgb[s..s + 3]);
        }
    }
    let boxes = img
        .boxes
        .iter()
        .map(|b| GtBox {
            bbox: [
                w as f32 - b.bbox[2],
                b.bbox[1],
                w as f32 - b.bbox[0],
                b.bbox[3],
            ],
            ..b.clone()
        })
        .collect();
    LabeledImage {
        rgb,
        boxes,
        ..img.clone()
    }
}

impl DetectorTrainer {
    /// A trainer for `model`, with a fresh optimiser.
    pub fn new(model: DetectorModel, cfg: TrainConfig) -> Result<Self, LearnError> {
        if cfg.batch_size == 0 || cfg.epochs == 0 || cfg.per_image == 0 {
            return Err(LearnError::Config {
                field: "train".into(),
                message: "epochs, batch_size and per_image must be at least 1".into(),
            });
        }
        let adam = Adam::new(cfg.adam, model.store.len());
        Ok(Self {
            model,
            adam,
            cfg,
            epoch: 0,
            history: Vec::new(),
        })
    }

    /// Learning rate after `step` of `total` steps (cosine decay).
    pub fn lr_at(&self, step: u64, total: u64) -> f32 {
        let t = (step as f64 / total.max(1) as f64).min(1.0);
        let lo = self.cfg.final_lr_fraction as f64;
        let f = lo + (1.0 - lo) * 0.5 * (1.0 + (std::f64::consts::PI * t).cos());
        (self.cfg.adam.lr as f64 * f) as f32
    }

    /// Trains one epoch over `train`; `progress(done, total)` after every batch.
    pub fn train_epoch(
        &mut self,
        train: &[LabeledImage],
        progress: &mut dyn FnMut(usize, usize),
    ) -> LossParts {
        let mut rng = ChaCha8Rng::seed_from_u64(
            self.cfg.seed ^ (self.epoch as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
        );
        // Worlds in random order, each world's images together (in random
        // order), so a batch holds several views of the same landmarks.
        let mut worlds: std::collections::BTreeMap<Option<u64>, Vec<usize>> = Default::default();
        for (i, img) in train.iter().enumerate() {
            worlds.entry(img.world_seed).or_default().push(i);
        }
        let mut groups: Vec<Vec<usize>> = worlds.into_values().collect();
        groups.shuffle(&mut rng);
        let mut order = Vec::with_capacity(train.len());
        for mut g in groups {
            g.shuffle(&mut rng);
            order.extend(g);
        }
        let per_epoch = train.len().div_ceil(self.cfg.batch_size) as u64;
        let total = per_epoch * self.cfg.epochs as u64;
        let sampling = Sampling {
            per_image: self.cfg.per_image,
            max_positives: (self.cfg.per_image / 4).max(1),
            ..Default::default()
        };
        let mut sum = LossParts::default();
        let mut batches = 0usize;
        for (bi, batch) in order.chunks(self.cfg.batch_size).enumerate() {
            let seeds: Vec<u64> = batch.iter().map(|_| rng.random()).collect();
            let flips: Vec<bool> = batch
                .iter()
                .map(|_| self.cfg.hflip && rng.random_bool(0.5))
                .collect();
            let model = &self.model;
            let p = &model.store.data;
            let imgs: Vec<LabeledImage> = batch
                .iter()
                .zip(&flips)
                .map(|(&i, &flip)| {
                    if flip {
                        hflip(&train[i])
                    } else {
                        train[i].clone()
                    }
                })
                .collect();
            let fws: Vec<TrainForward> = imgs
                .par_iter()
                .zip(seeds.par_iter())
                .map(|(img, &seed)| {
                    let x =
                        FeatureMap::from_rgb8(img.width as usize, img.height as usize, &img.rgb);
                    let mut r = ChaCha8Rng::seed_from_u64(seed);
                    model.forward_train(p, &x, &img.boxes, &sampling, &mut r)
                })
                .collect();
            // Embedding loss across the batch's positive windows.
            let fl = model.cfg.feature_len;
            let mut rows = Vec::new();
            let mut feats: Vec<&[f32]> = Vec::new();
            if self.cfg.embed_weight > 0.0 {
                for (bi2, (fw, img)) in fws.iter().zip(&imgs).enumerate() {
                    for (r, smp) in fw.picked.iter().enumerate() {
                        let inst = smp.gt.and_then(|g| img.boxes[g].instance_id);
                        if let (Some(instance), Some(world)) = (inst, img.world_seed) {
                            rows.push(EmbedRow {
                                image: bi2,
                                row: r,
                                world,
                                instance,
                            });
                            feats.push(&fw.out.f_roi[r * fl..(r + 1) * fl]);
                        }
                    }
                }
            }
            let (embed_loss, egrads) = contrastive(&rows, &feats, self.cfg.embed_margin);
            let mut df: Vec<Option<Vec<f32>>> = vec![None; fws.len()];
            let scale = self.cfg.embed_weight * batch.len() as f32;
            for (row, g) in rows.iter().zip(&egrads) {
                let d =
                    df[row.image].get_or_insert_with(|| vec![0.0; fws[row.image].out.rows * fl]);
                for (a, b) in d[row.row * fl..(row.row + 1) * fl].iter_mut().zip(g) {
                    *a += scale * b;
                }
            }
            let results: Vec<(Vec<f32>, LossParts)> = fws
                .par_iter()
                .zip(df.par_iter())
                .map(|(fw, d)| {
                    let mut g = vec![0.0; p.len()];
                    let l = model.backward_train(p, fw, d.as_deref(), &mut g);
                    (g, l)
                })
                .collect();
            sum.embed += embed_loss * batch.len() as f64;
            let mut grad = vec![0.0f32; p.len()];
            let k = 1.0 / batch.len() as f32;
            for (g, l) in &results {
                for (a, b) in grad.iter_mut().zip(g) {
                    *a += b * k;
                }
                sum.cls += l.cls;
                sum.reg += l.reg;
                sum.positives += l.positives;
                sum.sampled += l.sampled;
            }
            self.adam.cfg.lr = self.lr_at(self.adam.t, total);
            self.adam.step(&mut self.model.store.data, &grad);
            batches += batch.len();
            progress(bi + 1, per_epoch as usize);
        }
        self.epoch += 1;
        let n = batches.max(1) as f64;
        LossParts {
            cls: sum.cls / n,
            reg: sum.reg / n,
            embed: sum.embed / n,
            ..sum
        }
    }
}

/// Runs the detector over `images` (in parallel) and scores it at IoU 0.5.
pub fn evaluate(
    model: &DetectorModel,
    images: &[LabeledImage],
) -> (DetectionEval, DetectionSummary) {
    let preds: Vec<Vec<ScoredBox>> = images
        .par_iter()
        .map(|img| {
            let x = FeatureMap::from_rgb8(img.width as usize, img.height as usize, &img.rgb);
            model
                .detect_with_threshold(&x, 0.05)
                .into_iter()
                .map(|d| ScoredBox {
                    bbox: d.bbox,
                    score: d.score,
                })
                .collect()
        })
        .collect();
    let mut ev = DetectionEval::new(0.5);
    for (p, img) in preds.iter().zip(images) {
        ev.add(p, &img.boxes);
    }
    let s = ev.summary(model.cfg.score_threshold);
    (ev, s)
}
