//! Landmark detections on the robot: the same learned detector the
//! harness plugs into the simulator (`toponav_eval::perception`), run on
//! the frames that arrive on the image topic. Methods that use the
//! simulator's oracle in evaluation (`toponav-alg2`, `dwa`, ...) get no
//! detector here: there is no oracle on a robot, so their observations
//! carry empty detections.

use anyhow::Result;
use toponav_core::{CameraIntrinsics, Detections, Detector, Header, Image, LaserScan};
use toponav_eval::methods::detector_for;
use toponav_eval::perception::{shared_model, DetectorChoice};
use toponav_eval::TopoNavConfig;
use toponav_learn::detector::cnn::CnnDetector;

/// The detector a method uses on images, if any.
pub struct Perception {
    detector: Option<Box<dyn Detector>>,
    hfov_rad: f64,
    frames: u64,
}

impl std::fmt::Debug for Perception {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Perception")
            .field(
                "detector",
                &self.detector.as_ref().map(|d| d.name().to_string()),
            )
            .field("hfov_rad", &self.hfov_rad)
            .finish()
    }
}

impl Perception {
    /// The detector `method` uses (loads its weights), with the camera's
    /// horizontal field of view `hfov_deg` (degrees; default: the
    /// simulator camera's).
    pub fn for_method(method: &str, cfg: &TopoNavConfig, hfov_deg: Option<f64>) -> Result<Self> {
        let path = match detector_for(method) {
            DetectorChoice::Oracle => None,
            DetectorChoice::Cnn => Some(&cfg.perception.weights),
            DetectorChoice::CnnNoAttention => Some(&cfg.perception.weights_no_attention),
        };
        let detector: Option<Box<dyn Detector>> = match path {
            Some(p) => Some(Box::new(CnnDetector::new(
                shared_model(p, &toponav_eval::Models::new())?,
                p.clone(),
            ))),
            None => None,
        };
        Ok(Self {
            detector,
            hfov_rad: hfov_deg
                .unwrap_or(cfg.perception.camera.hfov_deg)
                .to_radians(),
            frames: 0,
        })
    }

    /// No detector (tests, or `node.use_camera = false`).
    pub fn none() -> Self {
        Self {
            detector: None,
            hfov_rad: 1.0,
            frames: 0,
        }
    }

    /// The detector's name, if there is one.
    pub fn detector_name(&self) -> Option<&str> {
        self.detector.as_ref().map(|d| d.name())
    }

    /// Runs the detector on `image` with the `scan` of about the same
    /// instant (ranges); writes `out` with a new frame header. Returns false
    /// (and leaves `out` alone) without a detector.
    pub fn detect(&mut self, image: &Image, scan: &LaserScan, out: &mut Detections) -> bool {
        let Some(d) = self.detector.as_mut() else {
            return false;
        };
        let k = CameraIntrinsics::from_hfov(image.width, image.height, self.hfov_rad);
        out.items.clear();
        d.detect(image, &k, scan, out);
        self.frames += 1;
        out.header = Header {
            stamp: image.header.stamp,
            seq: self.frames,
        };
        true
    }
}
