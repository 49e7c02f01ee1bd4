//! Everything the report says about a detector on a labelled split:
//! precision, recall and AP at IoU 0.5, the precision-recall curve,
//! re-identification of landmarks from their `f_ROI` (what `IsNewNode`
//! relies on), and the `IsNewNode` feature threshold that best separates
//! "same landmark" from "another landmark" pairs on that split (pick it on
//! the validation split, report it on the held-out split).

use super::cnn::unit;
use super::metrics::{reid_accuracy, DetectionEval, DetectionSummary, ReidSummary};
use super::model::DetectorModel;
use super::sample::{iou, LabeledImage, ScoredBox};
use crate::nn::FeatureMap;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A matched detection's `(instance id, world seed, unit feature)`.
type Reid = (u32, u64, Vec<f32>);

/// How well one distance threshold separates same-landmark pairs from
/// different-landmark pairs (same world, other images).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ThresholdChoice {
    /// Threshold on the Euclidean distance of unit-length features.
    pub threshold: f32,
    /// Same-landmark pairs at or below it (merged into the existing node).
    pub same_merged: f32,
    /// Different-landmark pairs above it (kept as separate nodes).
    pub different_kept: f32,
    /// Same-landmark pairs counted.
    pub same_pairs: usize,
    /// Different-landmark pairs counted.
    pub different_pairs: usize,
}

/// The assessment of one detector on one split.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Assessment {
    /// Detection at IoU 0.5 and the model's score threshold.
    pub detection: DetectionSummary,
    /// `(recall, precision, score)` points.
    pub pr_curve: Vec<(f32, f32, f32)>,
    /// Triplet re-identification on the features of matched detections.
    pub reid: ReidSummary,
    /// Best threshold for `IsNewNode` on this split.
    pub feature_threshold: ThresholdChoice,
    /// Ground-truth boxes matched by a detection (IoU >= 0.5), whose
    /// features the re-identification uses.
    pub matched: usize,
}

/// Runs the detector over `images` and assesses it.
pub fn assess(model: &DetectorModel, images: &[LabeledImage], seed: u64) -> Assessment {
    let per_image: Vec<(Vec<ScoredBox>, Vec<Reid>)> = images
        .par_iter()
        .map(|img| {
            let x = FeatureMap::from_rgb8(img.width as usize, img.height as usize, &img.rgb);
            let dets = model.detect_with_threshold(&x, 0.05);
            let mut feats = Vec::new();
            for g in img.boxes.iter().filter(|g| !g.ignore) {
                let (Some(inst), Some(world)) = (g.instance_id, img.world_seed) else {
                    continue;
                };
                let best = dets
                    .iter()
                    .filter(|d| d.score >= model.cfg.score_threshold)
                    .map(|d| (iou(&d.bbox, &g.bbox), d))
                    .filter(|(v, _)| *v >= 0.5)
                    .max_by(|a, b| a.0.total_cmp(&b.0));
                if let Some((_, d)) = best {
                    feats.push((inst, world, unit(&d.feature)));
                }
            }
            let boxes = dets
                .into_iter()
                .map(|d| ScoredBox {
                    bbox: d.bbox,
                    score: d.score,
                })
                .collect();
            (boxes, feats)
        })
        .collect();
    let mut ev = DetectionEval::new(0.5);
    let mut feats = Vec::new();
    for ((boxes, f), img) in per_image.into_iter().zip(images) {
        ev.add(&boxes, &img.boxes);
        feats.extend(f);
    }
    Assessment {
        detection: ev.summary(model.cfg.score_threshold),
        pr_curve: ev.pr_curve(),
        reid: reid_accuracy(&feats, seed, 20_000),
        feature_threshold: choose_threshold(&feats),
        matched: feats.len(),
    }
}

fn dist(a: &[f32], b: &[f32]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f32>()
        .sqrt()
}

/// The threshold maximising the mean of `same_merged` and
/// `different_kept` over all same-world pairs of `feats`.
pub fn choose_threshold(feats: &[(u32, u64, Vec<f32>)]) -> ThresholdChoice {
    let mut by_world: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (i, f) in feats.iter().enumerate() {
        by_world.entry(f.1).or_default().push(i);
    }
    let (mut same, mut diff) = (Vec::new(), Vec::new());
    for idx in by_world.values() {
        for (k, &i) in idx.iter().enumerate() {
            for &j in &idx[k + 1..] {
                let d = dist(&feats[i].2, &feats[j].2);
                if feats[i].0 == feats[j].0 {
                    same.push(d);
                } else {
                    diff.push(d);
                }
            }
        }
    }
    if same.is_empty() || diff.is_empty() {
        return ThresholdChoice::default();
    }
    same.sort_by(f32::total_cmp);
    diff.sort_by(f32::total_cmp);
    let mut best = ThresholdChoice::default();
    let mut best_score = -1.0f32;
    for step in 0..=200 {
        let t = step as f32 * 0.01;
        let merged = same.partition_point(|&d| d <= t) as f32 / same.len() as f32;
        let kept = 1.0 - diff.partition_point(|&d| d <= t) as f32 / diff.len() as f32;
        let score = (merged + kept) / 2.0;
        if score > best_score {
            best_score = score;
            best = ThresholdChoice {
                threshold: t,
                same_merged: merged,
                different_kept: kept,
                same_pairs: same.len(),
                different_pairs: diff.len(),
            };
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_threshold_separates_two_tight_clusters() {
        let f = |inst: u32, x: f32| (inst, 7u64, vec![x, 1.0 - x]);
        let feats = vec![f(1, 0.0), f(1, 0.02), f(2, 1.0), f(2, 0.98)];
        let c = choose_threshold(&feats);
        assert!(c.threshold > 0.02 && c.threshold < 1.4, "{c:?}");
        assert_eq!((c.same_merged, c.different_kept), (1.0, 1.0));
    }
}
