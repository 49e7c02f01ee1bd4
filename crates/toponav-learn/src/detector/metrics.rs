//! Detection metrics: non-maximum suppression, PASCAL-VOC matching,
//! precision/recall at a score threshold and all-point average precision.
//! Re-identification metrics are in [`reid`].

pub mod reid;

pub use reid::{reid_accuracy, ReidSummary};

use std::cmp::Ordering;

use serde::{Deserialize, Serialize};

use super::sample::{iou, GtBox, ScoredBox};

/// Orders boxes by descending score (NaN last), ties broken by the box
/// coordinates so the order never depends on the input order.
fn by_score_desc(a: &ScoredBox, b: &ScoredBox) -> Ordering {
    let key = |s: f32| if s.is_nan() { f32::NEG_INFINITY } else { s };
    key(b.score).total_cmp(&key(a.score)).then_with(|| {
        a.bbox
            .iter()
            .zip(&b.bbox)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(Ordering::Equal)
    })
}

/// Greedy non-maximum suppression: keeps the highest-scoring box, drops
/// every box overlapping it with IoU > `iou_threshold`, and repeats.
/// The result is sorted by descending score; equal scores are ordered by
/// box coordinates (deterministic whatever the input order).
pub fn nms(boxes: &mut Vec<ScoredBox>, iou_threshold: f32) {
    boxes.sort_by(by_score_desc);
    let mut kept: Vec<ScoredBox> = Vec::with_capacity(boxes.len());
    for b in boxes.drain(..) {
        if kept.iter().all(|k| iou(&k.bbox, &b.bbox) <= iou_threshold) {
            kept.push(b);
        }
    }
    *boxes = kept;
}

/// Accumulates predictions and ground truth over images (PASCAL-VOC
/// matching) and summarises them as precision, recall and AP.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectionEval {
    /// Minimum IoU for a prediction to match a ground-truth box (0.5 in
    /// PASCAL VOC), unitless.
    pub iou_threshold: f32,
    /// `(score, true positive?)` of every prediction that is a TP or an FP.
    records: Vec<(f32, bool)>,
    /// Non-ignored ground-truth boxes, count.
    gt: usize,
    /// Ignored ground-truth boxes, count.
    ignored_gt: usize,
    /// Predictions matched to an ignored box (neither TP nor FP), count.
    ignored_preds: usize,
    /// Images added, count.
    images: usize,
}

impl Default for DetectionEval {
    /// IoU threshold 0.5.
    fn default() -> Self {
        DetectionEval::new(0.5)
    }
}

/// Precision, recall and AP of a [`DetectionEval`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectionSummary {
    /// Matching IoU threshold, unitless.
    pub iou_threshold: f32,
    /// Predictions with a score below this were dropped for `tp`, `fp`,
    /// `fn_`, `precision`, `recall` and `f1` (`P_ROI`, in [0, 1]).
    pub score_threshold: f32,
    /// TP / (TP + FP) at the score threshold, in [0, 1]; 1 when nothing is
    /// predicted.
    pub precision: f32,
    /// TP / GT at the score threshold, in [0, 1]; 1 when there is no GT.
    pub recall: f32,
    /// Harmonic mean of precision and recall, in [0, 1].
    pub f1: f32,
    /// All-point interpolated average precision (VOC 2010+) over all
    /// scores, in [0, 1]; with no GT: 1 without false positives, else 0.
    pub ap: f32,
    /// True positives at the score threshold, count.
    pub tp: usize,
    /// False positives (unmatched predictions and duplicates), count.
    pub fp: usize,
    /// Missed non-ignored ground-truth boxes, count.
    pub fn_: usize,
    /// Non-ignored ground-truth boxes, count.
    pub gt: usize,
    /// Ignored ground-truth boxes (not counted in `gt`), count.
    pub ignored_gt: usize,
    /// Predictions (at any score) matched to an ignored box, count.
    pub ignored_preds: usize,
    /// Images evaluated, count.
    pub images: usize,
}

impl DetectionEval {
    /// An empty evaluation matching at `iou_threshold`.
    pub fn new(iou_threshold: f32) -> Self {
        DetectionEval {
            iou_threshold,
            records: Vec::new(),
            gt: 0,
            ignored_gt: 0,
            ignored_preds: 0,
            images: 0,
        }
    }

    /// Adds one image. Predictions are taken by descending score; each is a
    /// true positive if its best-IoU *unmatched, non-ignored* GT box has
    /// IoU >= `iou_threshold` (that box is then matched); otherwise, if it
    /// overlaps an ignored box with IoU >= `iou_threshold` it is neither TP
    /// nor FP (an ignored box may absorb several predictions, like COCO's
    /// crowd regions); otherwise it is a false positive, which includes a
    /// second detection of an already matched box.
    pub fn add(&mut self, preds: &[ScoredBox], gt: &[GtBox]) {
        self.images += 1;
        let n_ignored = gt.iter().filter(|g| g.ignore).count();
        self.ignored_gt += n_ignored;
        self.gt += gt.len() - n_ignored;
        let mut order: Vec<&ScoredBox> = preds.iter().collect();
        order.sort_by(|a, b| by_score_desc(a, b));
        let mut matched = vec![false; gt.len()];
        for p in order {
            let mut best: Option<(usize, f32)> = None;
            for (k, g) in gt.iter().enumerate() {
                if g.ignore || matched[k] {
                    continue;
                }
                let o = iou(&p.bbox, &g.bbox);
                if o >= self.iou_threshold && best.is_none_or(|(_, b)| o > b) {
                    best = Some((k, o));
                }
            }
            if let Some((k, _)) = best {
                matched[k] = true;
                self.records.push((p.score, true));
            } else if gt
                .iter()
                .any(|g| g.ignore && iou(&p.bbox, &g.bbox) >= self.iou_threshold)
            {
                self.ignored_preds += 1;
            } else {
                self.records.push((p.score, false));
            }
        }
    }

    /// Adds everything `other` has accumulated (for evaluating in parallel).
    pub fn merge(&mut self, other: &DetectionEval) {
        self.records.extend_from_slice(&other.records);
        self.gt += other.gt;
        self.ignored_gt += other.ignored_gt;
        self.ignored_preds += other.ignored_preds;
        self.images += other.images;
    }

    /// Records sorted by descending score (NaN last, TP before FP at equal
    /// score; ties are grouped by [`DetectionEval::pr_curve`] anyway).
    fn sorted(&self) -> Vec<(f32, bool)> {
        let mut r = self.records.clone();
        let key = |s: f32| if s.is_nan() { f32::NEG_INFINITY } else { s };
        r.sort_by(|a, b| key(b.0).total_cmp(&key(a.0)).then(b.1.cmp(&a.1)));
        r
    }

    /// The precision/recall curve as `(recall, precision, score)`, one point
    /// per distinct score from the highest down (recall non-decreasing):
    /// the operating point of keeping every prediction with at least that
    /// score. Precision is the raw, not the interpolated, value. Empty when
    /// there are no TP/FP predictions.
    pub fn pr_curve(&self) -> Vec<(f32, f32, f32)> {
        let r = self.sorted();
        let mut out = Vec::new();
        let (mut tp, mut fp) = (0usize, 0usize);
        for (i, &(score, is_tp)) in r.iter().enumerate() {
            if is_tp {
                tp += 1;
            } else {
                fp += 1;
            }
            let last_of_tie = r.get(i + 1).is_none_or(|n| n.0.total_cmp(&score).is_ne());
            if last_of_tie {
                let recall = if self.gt == 0 {
                    1.0
                } else {
                    tp as f32 / self.gt as f32
                };
                out.push((recall, tp as f32 / (tp + fp) as f32, score));
            }
        }
        out
    }

    /// Precision, recall, F1 and counts at `score_threshold` (predictions
    /// with `score >= score_threshold` are kept) and AP over all scores.
    pub fn summary(&self, score_threshold: f32) -> DetectionSummary {
        let kept = self.records.iter().filter(|r| r.0 >= score_threshold);
        let tp = kept.clone().filter(|r| r.1).count();
        let fp = kept.count() - tp;
        let precision = if tp + fp == 0 {
            1.0
        } else {
            tp as f32 / (tp + fp) as f32
        };
        let recall = if self.gt == 0 {
            1.0
        } else {
            tp as f32 / self.gt as f32
        };
        let f1 = if precision + recall > 0.0 {
            2.0 * precision * recall / (precision + recall)
        } else {
            0.0
        };
        DetectionSummary {
            iou_threshold: self.iou_threshold,
            score_threshold,
            precision,
            recall,
            f1,
            ap: self.average_precision(),
            tp,
            fp,
            fn_: self.gt - tp,
            gt: self.gt,
            ignored_gt: self.ignored_gt,
            ignored_preds: self.ignored_preds,
            images: self.images,
        }
    }

    /// All-point interpolated AP: the area under the precision envelope
    /// `p_interp(r) = max_{r' >= r} p(r')` of [`DetectionEval::pr_curve`].
    fn average_precision(&self) -> f32 {
        if self.gt == 0 {
            return if self.records.iter().any(|r| !r.1) {
                0.0
            } else {
                1.0
            };
        }
        let curve = self.pr_curve();
        let mut ap = 0.0f64;
        let mut prev_recall = 0.0f64;
        for (i, &(r, _, _)) in curve.iter().enumerate() {
            let envelope = curve[i..].iter().map(|c| c.1).fold(0.0f32, f32::max);
            ap += (r as f64 - prev_recall) * envelope as f64;
            prev_recall = r as f64;
        }
        ap as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gt(b: [f32; 4], ignore: bool) -> GtBox {
        GtBox {
            bbox: b,
            class: "tree".into(),
            instance_id: None,
            ignore,
        }
    }
    fn p(b: [f32; 4], score: f32) -> ScoredBox {
        ScoredBox { bbox: b, score }
    }
    const A: [f32; 4] = [0.0, 0.0, 10.0, 10.0];
    const B: [f32; 4] = [20.0, 0.0, 30.0, 10.0];
    const C: [f32; 4] = [40.0, 0.0, 50.0, 10.0];
    const FAR: [f32; 4] = [60.0, 0.0, 70.0, 10.0];

    #[test]
    fn nms_keeps_best_and_is_order_independent() {
        let mut v = vec![
            p([1.0, 0.0, 11.0, 10.0], 0.8),
            p(A, 0.9),
            p(B, 0.5),
            p([0.0, 1.0, 10.0, 11.0], 0.8),
        ];
        let mut w = v.clone();
        w.reverse();
        nms(&mut v, 0.5);
        nms(&mut w, 0.5);
        assert_eq!(v, vec![p(A, 0.9), p(B, 0.5)]);
        assert_eq!(v, w);
        // Two equal-score overlapping boxes: the same one wins either way.
        let mut x = vec![p([1.0, 0.0, 11.0, 10.0], 0.7), p(A, 0.7)];
        nms(&mut x, 0.5);
        assert_eq!(x, vec![p(A, 0.7)]);
    }

    #[test]
    fn perfect_predictions_score_one() {
        let mut e = DetectionEval::default();
        e.add(&[p(A, 0.9), p(B, 0.8)], &[gt(A, false), gt(B, false)]);
        e.add(&[p(C, 0.7)], &[gt(C, false)]);
        let s = e.summary(0.5);
        assert_eq!((s.tp, s.fp, s.fn_, s.gt, s.images), (3, 0, 0, 3, 2));
        assert_eq!((s.precision, s.recall, s.ap, s.f1), (1.0, 1.0, 1.0, 1.0));
    }

    #[test]
    fn duplicate_is_a_false_positive() {
        let mut e = DetectionEval::default();
        e.add(&[p(A, 0.9), p([0.0, 0.0, 10.0, 9.0], 0.8)], &[gt(A, false)]);
        let s = e.summary(0.0);
        assert_eq!((s.tp, s.fp, s.fn_), (1, 1, 0));
        assert_eq!(s.precision, 0.5);
        // The duplicate scores lower: AP is still 1.
        assert_eq!(s.ap, 1.0);
    }

    #[test]
    fn ignored_gt_is_neither_hit_nor_miss() {
        let mut e = DetectionEval::default();
        e.add(
            &[p(A, 0.9), p(B, 0.8)],
            &[gt(A, false), gt(B, true), gt(C, true)],
        );
        let s = e.summary(0.5);
        assert_eq!((s.tp, s.fp, s.fn_, s.gt, s.ignored_gt), (1, 0, 0, 1, 2));
        assert_eq!(s.ignored_preds, 1);
        assert_eq!((s.precision, s.recall, s.ap), (1.0, 1.0, 1.0));
    }

    #[test]
    fn hand_computed_ap_and_threshold() {
        // GT A, B, C; ranked TP, FP, TP, FP.
        let mut e = DetectionEval::default();
        e.add(
            &[
                p(A, 0.9),
                p(FAR, 0.8),
                p(B, 0.7),
                p([80.0, 0.0, 90.0, 10.0], 0.6),
            ],
            &[gt(A, false), gt(B, false), gt(C, false)],
        );
        // Recall 1/3 at precision 1, then 2/3 at precision 2/3:
        // AP = 1/3 * 1 + 1/3 * 2/3 = 5/9.
        let s = e.summary(0.75);
        assert!((s.ap - 5.0 / 9.0).abs() < 1e-6, "{}", s.ap);
        assert_eq!((s.tp, s.fp, s.fn_), (1, 1, 2));
        assert_eq!(s.precision, 0.5);
        assert!((s.recall - 1.0 / 3.0).abs() < 1e-6);
        let c = e.pr_curve();
        assert_eq!(c.len(), 4);
        assert_eq!(c[2], (2.0 / 3.0, 2.0 / 3.0, 0.7));
        // Merging two halves gives the same summary.
        let mut a = DetectionEval::default();
        a.add(&[p(A, 0.9), p(FAR, 0.8)], &[gt(A, false), gt(C, false)]);
        let mut b = DetectionEval::default();
        b.add(&[p(B, 0.7), p(FAR, 0.6)], &[gt(B, false)]);
        a.merge(&b);
        assert!((a.summary(0.75).ap - 5.0 / 9.0).abs() < 1e-6);
    }

    #[test]
    fn tied_scores_are_one_operating_point() {
        // A TP and an FP at the same score: one curve point, precision 1/2.
        let mut e = DetectionEval::default();
        e.add(&[p(FAR, 0.5), p(A, 0.5)], &[gt(A, false)]);
        assert_eq!(e.pr_curve(), vec![(1.0, 0.5, 0.5)]);
        assert_eq!(e.summary(0.0).ap, 0.5);
        // No GT at all: AP 1 without false positives, 0 with.
        let mut z = DetectionEval::default();
        z.add(&[], &[]);
        assert_eq!(z.summary(0.5).ap, 1.0);
        z.add(&[p(A, 0.3)], &[]);
        assert_eq!(z.summary(0.5).ap, 0.0);
    }
}
