//! Landmark detections: what a detector (the CNN of the paper, or the
//! simulator's oracle) reports for one camera frame.

use crate::header::Header;
use serde::{Deserialize, Serialize};

/// One detected landmark, object or tree.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Detection {
    /// Bearing of the landmark, radians, robot frame (counter-clockwise from x).
    pub bearing: f64,
    /// Range to the landmark, metres (from the LiDAR at that bearing).
    pub range: f64,
    /// Detection score `P_ROI` in [0, 1].
    pub score: f32,
    /// Appearance feature `f_ROI` (fixed length, default 64).
    pub feature: Vec<f32>,
}

/// All detections of one camera frame.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Detections {
    /// Stamp and sequence number of the frame.
    pub header: Header,
    /// The detections.
    pub items: Vec<Detection>,
}
