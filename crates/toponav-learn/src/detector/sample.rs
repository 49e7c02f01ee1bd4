//! What the detector learns from and what it outputs: labelled images and
//! scored boxes, in image pixels (row 0 at the top).

use serde::{Deserialize, Serialize};

/// A ground-truth box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GtBox {
    /// `[x0, y0, x1, y1]`, pixels, x1/y1 exclusive.
    pub bbox: [f32; 4],
    /// Class name (`tree`, `rock`, `structure`, `object`, or a COCO
    /// category name); the detector is binary (landmark or not).
    pub class: String,
    /// Landmark instance id, when known (simulated images).
    pub instance_id: Option<u32>,
    /// Too small or too occluded to be required: neither a hit nor a miss
    /// in the evaluation, and not a training positive or negative.
    pub ignore: bool,
}

/// An RGB image with its boxes.
#[derive(Debug, Clone, PartialEq)]
pub struct LabeledImage {
    /// Where it came from (file path, for messages).
    pub source: String,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width * height * 3` bytes, RGB, row-major.
    pub rgb: Vec<u8>,
    /// Ground truth.
    pub boxes: Vec<GtBox>,
    /// World seed the image was rendered in (simulated images), else `None`.
    pub world_seed: Option<u64>,
}

/// A detected box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScoredBox {
    /// `[x0, y0, x1, y1]`, pixels.
    pub bbox: [f32; 4],
    /// `P_ROI` in [0, 1].
    pub score: f32,
}

/// Intersection over union of two `[x0, y0, x1, y1]` boxes (0 when either
/// is empty).
pub fn iou(a: &[f32; 4], b: &[f32; 4]) -> f32 {
    let iw = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let ih = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = iw * ih;
    let area = |r: &[f32; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let union = area(a) + area(b) - inter;
    if union <= 0.0 {
        0.0
    } else {
        inter / union
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iou_of_identical_disjoint_and_half_overlapping_boxes() {
        let a = [0.0, 0.0, 10.0, 10.0];
        assert!((iou(&a, &a) - 1.0).abs() < 1e-6);
        assert_eq!(iou(&a, &[20.0, 0.0, 30.0, 10.0]), 0.0);
        // Overlap 5x10 = 50, union 150.
        assert!((iou(&a, &[5.0, 0.0, 15.0, 10.0]) - 1.0 / 3.0).abs() < 1e-6);
    }
}
