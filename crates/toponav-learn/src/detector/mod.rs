//! The landmark detector of the paper (Sec. III-B).

pub mod assess;
pub mod backbone;
pub mod cnn;
pub mod config;
pub mod data;
pub mod embed;
pub mod head;
pub mod metrics;
pub mod model;
pub mod persist;
pub mod sample;
pub mod step;
pub mod train;
pub mod window_plan;
pub mod windows;

pub use assess::{assess, Assessment, ThresholdChoice};
pub use cnn::CnnDetector;
pub use config::{Arch, CbamPlacement, DetectorConfig};
pub use data::{load_coco, load_sim_dataset, resize_to, MinBox};
pub use metrics::{nms, reid_accuracy, DetectionEval, DetectionSummary, ReidSummary};
pub use model::{Detected, DetectorModel, LossParts};
pub use persist::{load_detector, save_detector, LoadedDetector};
pub use sample::{iou, GtBox, LabeledImage, ScoredBox};
pub use train::{evaluate, DetectorTrainer, EpochRecord, TrainConfig};
pub use window_plan::WindowPlan;
pub use windows::Sampling;
