//! Which landmark detector a method uses: the simulator's oracle (fast,
//! ground-truth appearance features) or the learned CNN detector of the
//! paper (camera images, `f_ROI` features), with or without CBAM.
//! Weight files are loaded once per process and shared between episodes.

use crate::error::EvalError;
use crate::models::Models;
pub use crate::paths::resolve;
use serde::{Deserialize, Serialize};

use std::sync::Arc;
use toponav_learn::detector::{load_detector, CnnDetector, DetectorModel};
use toponav_sim::sensors::CameraConfig;
use toponav_sim::Env;

/// The `[perception]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PerceptionConfig {
    /// Weights of the detector with CBAM (method `toponav`). A relative
    /// path is looked up in the working folder, then in the repository.
    pub weights: String,
    /// Weights of the detector trained without CBAM (`toponav-no-attention`).
    pub weights_no_attention: String,
    /// The robot's camera (the detector runs at `camera.rate_hz`).
    pub camera: CameraConfig,
    /// `IsNewNode` feature threshold for the CNN's unit-length `f_ROI`
    /// (Euclidean distance on the unit sphere, 0..2); replaces
    /// `toponav.map.feature_threshold`, which is scaled for the oracle's
    /// features. Default 0.78: the distance that best separated "same
    /// landmark, other image" from "another landmark of the same world"
    /// pairs of the shipped detector on the validation images (62 % of
    /// same pairs merged, 76 % of different pairs kept apart;
    /// `assets/detector/detector.json`).
    pub feature_threshold: f64,
}

impl Default for PerceptionConfig {
    fn default() -> Self {
        Self {
            weights: "assets/detector/detector.safetensors".into(),
            weights_no_attention: "assets/detector/detector-no-attention.safetensors".into(),
            camera: CameraConfig::default(),
            feature_threshold: 0.78,
        }
    }
}

/// The detector a method uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DetectorChoice {
    /// The simulator's oracle.
    Oracle,
    /// The CNN with CBAM.
    Cnn,
    /// The CNN trained without CBAM.
    CnnNoAttention,
}

/// The detector model stored at `path`, loaded once per [`Models`].
pub fn shared_model(path: &str, models: &Models) -> Result<Arc<DetectorModel>, EvalError> {
    models.detector(
        path,
        |p| load_detector(p).map(|d| d.model),
        |e| format!("{e} (detector weights; train them with `toponav train-detector`)"),
    )
}

impl PerceptionConfig {
    /// Plugs the detector `choice` into `env` (nothing for the oracle).
    pub fn plug_choice(
        &self,
        env: &mut Env,
        choice: DetectorChoice,
        models: &Models,
    ) -> Result<(), EvalError> {
        let path = match choice {
            DetectorChoice::Oracle => {
                env.clear_detector();
                return Ok(());
            }
            DetectorChoice::Cnn => &self.weights,
            DetectorChoice::CnnNoAttention => &self.weights_no_attention,
        };
        let model = shared_model(path, models)?;
        env.set_detector(
            Box::new(CnnDetector::new(model, path.clone())),
            self.camera.clone(),
        )?;
        Ok(())
    }

    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), EvalError> {
        self.camera.validate().map_err(|e| EvalError::Config {
            message: format!("perception.{e}"),
        })?;
        if !(self.feature_threshold.is_finite() && self.feature_threshold >= 0.0) {
            return Err(EvalError::Config {
                message: "perception.feature_threshold: must be finite and >= 0".into(),
            });
        }
        Ok(())
    }
}
