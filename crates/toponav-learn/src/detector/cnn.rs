//! The learned detector behind the [`Detector`] seam: what `toponav` uses
//! in place of the simulator's oracle. Per camera frame: resample to the
//! model's input size if needed, run the model, and turn each box into a
//! [`Detection`]: bearing from the box's centre column (pinhole
//! intrinsics), range from the LiDAR at that bearing (the nearest return
//! across the box's angular width; boxes with no return — beyond the
//! LiDAR's range — are dropped), `P_ROI` as score, and `f_ROI` scaled to
//! unit length as the node feature (so `IsNewNode`'s threshold is a
//! distance on the unit sphere, 0..2).

use super::backbone::BackboneCache;
use super::data::resize_to;
use super::model::DetectorModel;
use super::persist::load_detector;
use super::sample::LabeledImage;
use crate::error::LearnError;
use std::path::Path;
use std::sync::Arc;
use toponav_core::{
    range_at_bearing, CameraIntrinsics, Detection, Detections, Detector, Image, LaserScan,
};

/// A detector model bound to the control loop.
#[derive(Debug, Clone)]
pub struct CnnDetector {
    model: Arc<DetectorModel>,
    name: String,
    /// The backbone's buffers, reused from frame to frame.
    scratch: BackboneCache,
}

impl CnnDetector {
    /// Wraps a model (shared: one copy of the weights for many episodes).
    pub fn new(model: Arc<DetectorModel>, name: impl Into<String>) -> Self {
        Self {
            model,
            name: name.into(),
            scratch: BackboneCache::default(),
        }
    }

    /// Loads a weight file.
    pub fn load(path: &Path) -> Result<Self, LearnError> {
        let model = load_detector(path)?.model;
        Ok(Self::new(Arc::new(model), path.display().to_string()))
    }

    /// The model.
    pub fn model(&self) -> &Arc<DetectorModel> {
        &self.model
    }
}

/// Scales `f` to unit Euclidean length (a zero vector stays zero).
pub fn unit(f: &[f32]) -> Vec<f32> {
    let n = f.iter().map(|v| v * v).sum::<f32>().sqrt();
    if n > 0.0 {
        f.iter().map(|v| v / n).collect()
    } else {
        f.to_vec()
    }
}

impl Detector for CnnDetector {
    fn name(&self) -> &str {
        &self.name
    }

    fn feature_len(&self) -> usize {
        self.model.cfg.feature_len
    }

    fn detect(
        &mut self,
        image: &Image,
        camera: &CameraIntrinsics,
        scan: &LaserScan,
        out: &mut Detections,
    ) {
        out.items.clear();
        let cfg = &self.model.cfg;
        if image.width == 0
            || image.height == 0
            || image.data.len() != image.width as usize * image.height as usize * 3
        {
            return;
        }
        let x = if image.width == cfg.input_width && image.height == cfg.input_height {
            self.model.input(&image.data)
        } else {
            let li = LabeledImage {
                source: String::new(),
                width: image.width,
                height: image.height,
                rgb: image.data.clone(),
                boxes: Vec::new(),
                world_seed: None,
            };
            self.model
                .input(&resize_to(&li, cfg.input_width, cfg.input_height).rgb)
        };
        let Ok(x) = x else { return };
        let sx = image.width as f64 / cfg.input_width as f64;
        let half_beam = scan.angle_increment.abs() / 2.0;
        for d in self.model.detect_in(&x, &mut self.scratch) {
            let (c0, c1) = (d.bbox[0] as f64 * sx, d.bbox[2] as f64 * sx);
            let bearing = camera.column_bearing((c0 + c1) / 2.0);
            let half = ((camera.column_bearing(c0) - camera.column_bearing(c1)).abs() / 2.0)
                .max(half_beam);
            let Some(range) = range_at_bearing(scan, bearing, half) else {
                continue;
            };
            out.items.push(Detection {
                bearing,
                range,
                score: d.score,
                feature: unit(&d.feature),
            });
        }
    }
}
