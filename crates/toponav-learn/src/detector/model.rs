//! The detector model: backbone + ROI head over fixed sliding windows;
//! inference (scores, boxes, NMS, `f_ROI`) and the training loss with its
//! gradient for one image.

use super::backbone::{Backbone, BackboneCache};
use super::config::DetectorConfig;
use super::head::{Bin, RoiHead};
use super::sample::iou;
use super::window_plan::WindowPlan;
use super::windows::{decode, windows};
use crate::error::LearnError;
use crate::nn::{sigmoid, FeatureMap, ParamStore};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// One detection in input pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Detected {
    /// `[x0, y0, x1, y1]`, input pixels.
    pub bbox: [f32; 4],
    /// `P_ROI` in [0, 1].
    pub score: f32,
    /// `f_ROI` (length `feature_len`), as the head computes it.
    pub feature: Vec<f32>,
}

/// Loss of one image (or a sum over images).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LossParts {
    /// Binary cross-entropy of `P_ROI`, mean over sampled windows.
    pub cls: f64,
    /// Smooth-L1 box regression, mean over positive windows.
    pub reg: f64,
    /// Positive windows sampled.
    pub positives: usize,
    /// Windows sampled.
    pub sampled: usize,
    /// Landmark embedding loss (trainer, across images), mean over pairs.
    pub embed: f64,
}

/// Intersection over the area of the smaller box (1 when one box lies
/// inside the other).
pub fn overlap_of_smaller(a: &[f32; 4], b: &[f32; 4]) -> f32 {
    let iw = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let ih = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let area = |r: &[f32; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let small = area(a).min(area(b));
    if small <= 0.0 {
        0.0
    } else {
        iw * ih / small
    }
}

/// The model and its parameters.
#[derive(Debug, Clone)]
pub struct DetectorModel {
    /// Configuration it was built from.
    pub cfg: DetectorConfig,
    /// All parameters.
    pub store: ParamStore,
    /// Backbone.
    pub backbone: Backbone,
    /// ROI head.
    pub head: RoiHead,
    /// Sliding windows, input pixels.
    pub windows: Vec<[f32; 4]>,
    pub(crate) bins: Vec<Vec<Bin>>,
    /// Inference work shared between windows with the same bins.
    plan: WindowPlan,
    fmap: (usize, usize),
}

impl DetectorModel {
    /// A freshly initialised model (seed `cfg.seed`).
    pub fn new(cfg: &DetectorConfig) -> Result<Self, LearnError> {
        cfg.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        let mut store = ParamStore::new();
        let backbone = Backbone::new(cfg, &mut store, &mut rng);
        let head = RoiHead::new(
            &mut store,
            backbone.channels,
            cfg.roi_bins,
            cfg.feature_len,
            &mut rng,
        );
        let fmap = backbone.out_hw(cfg.input_height as usize, cfg.input_width as usize);
        let windows = windows(cfg);
        let bins = windows
            .iter()
            .map(|w| head.bins_of(w, backbone.stride, fmap.0, fmap.1))
            .collect::<Vec<_>>();
        let plan = WindowPlan::new(&bins);
        Ok(Self {
            cfg: cfg.clone(),
            store,
            backbone,
            head,
            windows,
            bins,
            plan,
            fmap,
        })
    }

    /// How inference shares work between windows.
    pub fn plan(&self) -> &WindowPlan {
        &self.plan
    }

    /// Feature-map rows and columns.
    pub fn feature_hw(&self) -> (usize, usize) {
        self.fmap
    }

    /// The network input for an RGB8 image of the configured size.
    pub fn input(&self, rgb: &[u8]) -> Result<FeatureMap, LearnError> {
        let (w, h) = (
            self.cfg.input_width as usize,
            self.cfg.input_height as usize,
        );
        if rgb.len() != w * h * 3 {
            return Err(LearnError::Config {
                field: "image".into(),
                message: format!(
                    "expected {w}x{h} RGB ({} bytes), got {} bytes",
                    w * h * 3,
                    rgb.len()
                ),
            });
        }
        Ok(FeatureMap::from_rgb8(w, h, rgb))
    }

    /// Detects landmarks with parameters `p` (normally `self.store.data`):
    /// every window scored, boxes regressed, thresholded, NMS, best first.
    pub fn detect_with(&self, p: &[f32], x: &FeatureMap) -> Vec<Detected> {
        self.detect_params(
            p,
            x,
            self.cfg.score_threshold,
            &mut BackboneCache::default(),
        )
    }

    /// [`DetectorModel::detect`] keeping everything scored at or above
    /// `threshold` (for precision-recall curves).
    pub fn detect_with_threshold(&self, x: &FeatureMap, threshold: f32) -> Vec<Detected> {
        let p = &self.store.data;
        self.detect_params(p, x, threshold, &mut BackboneCache::default())
    }

    /// [`DetectorModel::detect`] reusing the buffers of `cache` (a frame
    /// loop keeps one cache and allocates nothing per frame for the
    /// backbone's im2col matrices; the result does not depend on what the
    /// cache held before).
    pub fn detect_in(&self, x: &FeatureMap, cache: &mut BackboneCache) -> Vec<Detected> {
        self.detect_params(&self.store.data, x, self.cfg.score_threshold, cache)
    }

    fn detect_params(
        &self,
        p: &[f32],
        x: &FeatureMap,
        threshold: f32,
        cache: &mut BackboneCache,
    ) -> Vec<Detected> {
        let f = self.backbone.forward(p, x, cache);
        let out = self.plan.forward(&self.head, p, &f);
        let (w, h) = (self.cfg.input_width as f32, self.cfg.input_height as f32);
        let fl = self.cfg.feature_len;
        let mut cands: Vec<Detected> = (0..self.windows.len())
            .filter_map(|r| {
                let s = self.plan.set_of(r);
                let score = sigmoid(out.logits[s]);
                (score >= threshold).then(|| Detected {
                    bbox: decode(&self.windows[r], &out.reg[s * 4..s * 4 + 4], w, h),
                    score,
                    feature: out.f_roi[s * fl..(s + 1) * fl].to_vec(),
                })
            })
            .collect();
        cands.sort_by(|a, b| b.score.total_cmp(&a.score));
        let mut kept: Vec<Detected> = Vec::new();
        for c in cands {
            if kept.len() >= self.cfg.max_detections {
                break;
            }
            if kept.iter().all(|k| {
                iou(&k.bbox, &c.bbox) < self.cfg.nms_iou
                    && overlap_of_smaller(&k.bbox, &c.bbox) < self.cfg.nms_min_overlap
            }) {
                kept.push(c);
            }
        }
        kept
    }

    /// [`DetectorModel::detect_with`] with the model's own parameters.
    pub fn detect(&self, x: &FeatureMap) -> Vec<Detected> {
        self.detect_with(&self.store.data, x)
    }

    /// Multiply-accumulates of one forward pass (backbone convolutions and
    /// head layers once per distinct set of pooling bins, see
    /// [`WindowPlan`]).
    pub fn forward_macs(&self) -> usize {
        let (mut h, mut w) = (
            self.cfg.input_height as usize,
            self.cfg.input_width as usize,
        );
        let mut macs = self.backbone.stem.macs(h, w);
        (h, w) = self.backbone.stem.out_hw(h, w);
        if let Some(pool) = &self.backbone.pool {
            (h, w) = pool.out_hw(h, w);
        }
        for b in &self.backbone.blocks {
            let (h0, w0) = (h, w);
            for c in &b.convs {
                macs += c.macs(h, w);
                (h, w) = c.out_hw(h, w);
            }
            if let Some(pr) = &b.proj {
                macs += pr.macs(h0, w0);
            }
        }
        let hd = &self.head;
        macs + self.plan.distinct_sets() * (hd.fc.inputs * hd.fc.outputs + hd.fc.outputs * 5)
    }
}
