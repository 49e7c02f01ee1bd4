//! Prior experience: what a method that needs a teach run (PlaceNav, ViNG,
//! LTVN) is given before its timed episodes.
//!
//! A teach traversal is a sequence of [`Keyframe`]s recorded while a robot
//! drove through the environment: the pose it believed it had in the *map
//! frame* (the frame in which the harness or the robot's operator later gives
//! each episode's initial pose, see [`crate::Agent::set_initial_pose`]) and
//! what its sensors saw there. The keyframes hold raw observations, not
//! descriptors, so every method builds its own place representation from
//! the same data (`placenav` encodes the camera frames with its learned place
//! descriptor; `ving` and `ltvn` use the scans and detections).

use crate::detection::Detection;
use crate::geometry::Pose2;
use crate::image::Image;
use crate::msgs::LaserScan;

/// One recorded moment of a teach traversal.
#[derive(Debug, Clone, PartialEq)]
pub struct Keyframe {
    /// Time since the traversal started, seconds.
    pub time_s: f64,
    /// Pose of base_link in the map frame as the teach robot estimated it
    /// (its odometry, registered at the start of each leg), metres and
    /// radians.
    pub pose: Pose2,
    /// The LiDAR scan at that moment (laser frame, REP-117 values).
    pub scan: LaserScan,
    /// The detector's latest landmark detections (robot frame), with their
    /// `f_ROI` features.
    pub detections: Vec<Detection>,
    /// The camera frame at that moment, as the recording keeps it (the
    /// harness's teach tour stores it area-averaged to half resolution,
    /// `toponav_eval::teach::KEYFRAME_IMAGE_SCALE`, to keep tours small);
    /// `None` when the robot had no camera.
    pub image: Option<Image>,
}

/// A prior traversal of one environment.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Experience {
    /// Keyframes in the order they were recorded.
    pub keyframes: Vec<Keyframe>,
    /// Duration of the traversal, seconds of simulation (or robot) time.
    pub duration_s: f64,
    /// Distance driven, metres.
    pub length_m: f64,
}

impl Experience {
    /// Whether the traversal recorded nothing.
    pub fn is_empty(&self) -> bool {
        self.keyframes.is_empty()
    }
}
