//! Detector configuration. The paper (Sec. III-B) names the parts —
//! ResNet-50 backbone, CBAM refinement, sliding-window ROIs, ROI pooling to
//! `f_ROI`, a binary classifier `P_ROI` — but no sizes; the defaults here
//! are a small ResNet for a 2-core CPU, chosen by measurement (ARCHITECTURE.md).

use crate::error::LearnError;
use serde::{Deserialize, Serialize};

/// Which residual network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Arch {
    /// Basic blocks, stem 3x3/2, stages of `widths`, one block each:
    /// stride 8 overall. The CPU default.
    Small,
    /// ResNet-50 (He et al., 2016): stem 7x7/2 + max-pool 3x3/2, bottleneck
    /// stages [3, 4, 6, 3] of widths [64, 128, 256, 512] (x4 expansion);
    /// the paper's backbone. Stride 32, so it needs larger images than the
    /// 128x64 default camera to have more than a few feature cells.
    Resnet50,
}

/// Where CBAM refines the features.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CbamPlacement {
    /// No attention: the "w/o Attention" ablation of Table II.
    None,
    /// On the residual branch of every block (Woo et al., 2018).
    EveryBlock,
    /// Once, on the backbone's final feature map (the paper's wording:
    /// "CBAM refines the feature map").
    Final,
}

/// The whole detector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectorConfig {
    /// Input width, pixels (images of another size are resampled).
    pub input_width: u32,
    /// Input height, pixels.
    pub input_height: u32,
    /// Backbone.
    pub arch: Arch,
    /// Stage widths (channels) of the `small` backbone.
    pub widths: Vec<usize>,
    /// CBAM placement. Default `final`: on the validation images it gave
    /// AP@0.5 0.669 against 0.656 for CBAM in every block and 0.645 without
    /// CBAM (one training run each, 12 epochs; ARCHITECTURE.md), and it is
    /// the cheaper of the two.
    pub cbam: CbamPlacement,
    /// CBAM channel reduction `r` (Woo et al. use 16).
    pub cbam_reduction: usize,
    /// ROI pooling bins (rows x columns) per window: max pooling per bin.
    pub roi_bins: [usize; 2],
    /// Length of `f_ROI`, the node feature (the TopoNav core's default 64).
    pub feature_len: usize,
    /// Sliding windows: widths, pixels.
    pub window_widths_px: Vec<f32>,
    /// Sliding windows: vertical spans `[top, bottom]`, pixels; objects
    /// stand on the ground, so their boxes span the horizon.
    pub window_spans_px: Vec<[f32; 2]>,
    /// Sliding windows: horizontal step of window centres, pixels.
    pub window_step_px: f32,
    /// Detections below this `P_ROI` are dropped. This and the two NMS
    /// settings are the operating point, chosen after training for the best
    /// F1 on the validation images (`examples/nms_sweep.rs`: 0.6 / 0.2 /
    /// 0.7 gave precision 0.672, recall 0.673, against 0.545 / 0.721 at
    /// 0.5 / 0.3 / off).
    pub score_threshold: f32,
    /// Non-maximum suppression IoU.
    pub nms_iou: f32,
    /// Non-maximum suppression also drops a box whose intersection with a
    /// kept box covers this fraction of the smaller of the two (thin
    /// objects: side-by-side duplicates have a low IoU); 1 turns it off.
    pub nms_min_overlap: f32,
    /// Most detections kept per image.
    pub max_detections: usize,
    /// Initialisation seed.
    pub seed: u64,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        Self {
            input_width: 128,
            input_height: 64,
            arch: Arch::Small,
            widths: vec![16, 32, 64],
            cbam: CbamPlacement::Final,
            cbam_reduction: 8,
            roi_bins: [2, 2],
            feature_len: 64,
            window_widths_px: vec![6.0, 12.0, 24.0, 48.0],
            window_spans_px: vec![
                [0.0, 40.0],
                [0.0, 56.0],
                [14.0, 40.0],
                [24.0, 38.0],
                [28.0, 34.0],
            ],
            window_step_px: 4.0,
            score_threshold: 0.6,
            nms_iou: 0.2,
            nms_min_overlap: 0.7,
            max_detections: 16,
            seed: 0,
        }
    }
}

impl DetectorConfig {
    /// The same detector without attention (Table II, "w/o Attention").
    pub fn without_attention(&self) -> Self {
        Self {
            cbam: CbamPlacement::None,
            ..self.clone()
        }
    }

    /// Checks ranges; errors name the field (`detector.<field>`).
    pub fn validate(&self) -> Result<(), LearnError> {
        let bad = |f: &str, m: &str| {
            Err(LearnError::Config {
                field: format!("detector.{f}"),
                message: m.into(),
            })
        };
        if !(8..=2048).contains(&self.input_width) {
            return bad("input_width", "must be 8..=2048 pixels");
        }
        if !(8..=2048).contains(&self.input_height) {
            return bad("input_height", "must be 8..=2048 pixels");
        }
        if self.arch == Arch::Small && (self.widths.is_empty() || self.widths.len() > 6) {
            return bad("widths", "needs 1 to 6 stages");
        }
        if self.widths.iter().any(|&w| w == 0 || w > 2048) {
            return bad("widths", "channels must be 1..=2048");
        }
        if self.cbam_reduction == 0 {
            return bad("cbam_reduction", "must be at least 1");
        }
        if self.roi_bins.iter().any(|&b| b == 0 || b > 7) {
            return bad("roi_bins", "must be 1..=7");
        }
        if !(1..=4096).contains(&self.feature_len) {
            return bad("feature_len", "must be 1..=4096");
        }
        if self.window_widths_px.is_empty()
            || self
                .window_widths_px
                .iter()
                .any(|w| !(w.is_finite() && *w > 0.0))
        {
            return bad("window_widths_px", "needs positive widths");
        }
        if self.window_spans_px.is_empty()
            || self
                .window_spans_px
                .iter()
                .any(|s| !(s[0].is_finite() && s[1].is_finite() && s[1] > s[0]))
        {
            return bad("window_spans_px", "needs [top, bottom] with bottom > top");
        }
        if !(self.window_step_px.is_finite() && self.window_step_px >= 1.0) {
            return bad("window_step_px", "must be at least 1 pixel");
        }
        if !(0.0..=1.0).contains(&self.score_threshold) {
            return bad("score_threshold", "must be in [0, 1]");
        }
        if !(0.0..=1.0).contains(&self.nms_iou) {
            return bad("nms_iou", "must be in [0, 1]");
        }
        if !(0.0..=1.0).contains(&self.nms_min_overlap) {
            return bad("nms_min_overlap", "must be in [0, 1]");
        }
        if self.max_detections == 0 {
            return bad("max_detections", "must be at least 1");
        }
        Ok(())
    }
}
