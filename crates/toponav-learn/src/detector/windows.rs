//! Sliding windows over the image (the paper's "sliding window approach
//! over the refined feature map"), their matching to ground truth for
//! training, and the box coding of the regression head (Girshick, 2015).

use super::config::DetectorConfig;
use super::sample::{iou, GtBox};
use rand::seq::SliceRandom;
use rand::Rng;

/// Every window `[x0, y0, x1, y1]` in input pixels: centres every
/// `window_step_px` columns, each width, each vertical span.
pub fn windows(cfg: &DetectorConfig) -> Vec<[f32; 4]> {
    let w = cfg.input_width as f32;
    let mut out = Vec::new();
    let mut cx = cfg.window_step_px / 2.0;
    while cx < w {
        for &ww in &cfg.window_widths_px {
            for span in &cfg.window_spans_px {
                let x0 = (cx - ww / 2.0).max(0.0);
                let x1 = (cx + ww / 2.0).min(w);
                let y0 = span[0].clamp(0.0, cfg.input_height as f32);
                let y1 = span[1].clamp(0.0, cfg.input_height as f32);
                if x1 - x0 >= 1.0 && y1 - y0 >= 1.0 {
                    out.push([x0, y0, x1, y1]);
                }
            }
        }
        cx += cfg.window_step_px;
    }
    out
}

/// Regression target `(tx, ty, tw, th)` that moves window `a` onto box `g`.
pub fn encode(a: &[f32; 4], g: &[f32; 4]) -> [f32; 4] {
    let (aw, ah) = (a[2] - a[0], a[3] - a[1]);
    let (gw, gh) = ((g[2] - g[0]).max(0.5), (g[3] - g[1]).max(0.5));
    let (ax, ay) = (a[0] + aw / 2.0, a[1] + ah / 2.0);
    let (gx, gy) = (g[0] + gw / 2.0, g[1] + gh / 2.0);
    [
        (gx - ax) / aw,
        (gy - ay) / ah,
        (gw / aw).ln(),
        (gh / ah).ln(),
    ]
}

/// The box that regression output `t` gives for window `a`, clipped to
/// the `width x height` image.
pub fn decode(a: &[f32; 4], t: &[f32], width: f32, height: f32) -> [f32; 4] {
    let (aw, ah) = (a[2] - a[0], a[3] - a[1]);
    let (ax, ay) = (a[0] + aw / 2.0, a[1] + ah / 2.0);
    let cx = ax + t[0].clamp(-4.0, 4.0) * aw;
    let cy = ay + t[1].clamp(-4.0, 4.0) * ah;
    let w = aw * t[2].clamp(-4.0, 4.0).exp();
    let h = ah * t[3].clamp(-4.0, 4.0).exp();
    [
        (cx - w / 2.0).clamp(0.0, width),
        (cy - h / 2.0).clamp(0.0, height),
        (cx + w / 2.0).clamp(0.0, width),
        (cy + h / 2.0).clamp(0.0, height),
    ]
}

/// One sampled training window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampled {
    /// Index into [`windows`].
    pub window: usize,
    /// Regression target when positive.
    pub target: Option<[f32; 4]>,
    /// The ground-truth box it matches, when positive.
    pub gt: Option<usize>,
}

/// IoU thresholds and sample sizes for training (Fast R-CNN's rule:
/// positives at IoU >= 0.5, negatives below, a quarter positives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Windows at or above this IoU with a box are positives.
    pub positive_iou: f32,
    /// Windows below this IoU with every box are negatives (Fast R-CNN's
    /// background range reaches 0.5, so near misses are taught too).
    pub negative_iou: f32,
    /// Windows at or above this IoU with an ignored box are not sampled.
    pub ignore_iou: f32,
    /// The best window of a box is a positive if its IoU reaches this.
    pub best_iou: f32,
    /// Windows per image.
    pub per_image: usize,
    /// Most positives per image.
    pub max_positives: usize,
}

impl Default for Sampling {
    fn default() -> Self {
        Self {
            positive_iou: 0.5,
            negative_iou: 0.5,
            ignore_iou: 0.3,
            best_iou: 0.25,
            per_image: 64,
            max_positives: 16,
        }
    }
}

/// Samples training windows for one image. Windows overlapping an ignored
/// box (IoU >= `ignore_iou`) are neither positive nor negative.
pub fn sample<R: Rng + ?Sized>(
    wins: &[[f32; 4]],
    gt: &[GtBox],
    s: &Sampling,
    rng: &mut R,
) -> Vec<Sampled> {
    let mut best_of_box = vec![(0.0f32, usize::MAX); gt.len()];
    let mut pos = Vec::new();
    let mut neg = Vec::new();
    for (wi, w) in wins.iter().enumerate() {
        let (mut best, mut at, mut near_ignored) = (0.0f32, usize::MAX, false);
        for (gi, g) in gt.iter().enumerate() {
            let v = iou(w, &g.bbox);
            if g.ignore {
                near_ignored |= v >= s.ignore_iou;
                continue;
            }
            if v > best {
                best = v;
                at = gi;
            }
            if v > best_of_box[gi].0 {
                best_of_box[gi] = (v, wi);
            }
        }
        if best >= s.positive_iou {
            pos.push((wi, at));
        } else if best < s.negative_iou && !near_ignored {
            neg.push(wi);
        }
    }
    for (gi, &(v, wi)) in best_of_box.iter().enumerate() {
        if v >= s.best_iou && v < s.positive_iou && !pos.iter().any(|p| p.0 == wi) {
            pos.push((wi, gi));
        }
    }
    pos.shuffle(rng);
    pos.truncate(s.max_positives);
    neg.shuffle(rng);
    neg.truncate(s.per_image.saturating_sub(pos.len()));
    let mut out: Vec<Sampled> = pos
        .iter()
        .map(|&(wi, gi)| Sampled {
            window: wi,
            target: Some(encode(&wins[wi], &gt[gi].bbox)),
            gt: Some(gi),
        })
        .collect();
    out.extend(neg.iter().map(|&wi| Sampled {
        window: wi,
        target: None,
        gt: None,
    }));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_inverts_encode() {
        let a = [10.0, 0.0, 22.0, 40.0];
        let g = [12.5, 3.0, 20.0, 37.0];
        let b = decode(&a, &encode(&a, &g), 128.0, 64.0);
        for k in 0..4 {
            assert!((b[k] - g[k]).abs() < 1e-4, "{b:?}");
        }
    }

    #[test]
    fn every_box_of_the_default_layout_gets_a_positive_window() {
        let cfg = DetectorConfig::default();
        let wins = windows(&cfg);
        let gt = vec![GtBox {
            bbox: [50.0, 4.0, 58.0, 38.0],
            class: "tree".into(),
            instance_id: None,
            ignore: false,
        }];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        use rand::SeedableRng;
        let s = sample(&wins, &gt, &Sampling::default(), &mut rng);
        assert!(s.iter().any(|x| x.target.is_some()));
        assert!(s.len() <= 64 && s.iter().filter(|x| x.target.is_none()).count() > 30);
    }
}
