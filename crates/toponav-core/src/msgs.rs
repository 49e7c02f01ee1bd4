//! Sensor messages, shaped like their ROS counterparts so adapters stay thin.

use crate::detection::Detections;
use crate::geometry::{Pose2, Twist, Vec2};
pub use crate::header::Header;
use crate::image::Image;
use serde::{Deserialize, Serialize};

/// A planar laser scan with REP-117 semantics.
///
/// `ranges[i]` is the distance in metres along the beam at angle
/// `angle_min + i * angle_increment` (robot/laser frame, counter-clockwise):
/// a finite value in `[range_min, range_max]` is a return, `+inf` means no
/// return within `range_max`, `-inf` an object closer than `range_min`, and
/// `NaN` an invalid reading.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LaserScan {
    /// Stamp and sequence number.
    pub header: Header,
    /// Angle of the first beam, radians, laser frame.
    pub angle_min: f64,
    /// Angle between consecutive beams, radians.
    pub angle_increment: f64,
    /// Minimum valid range, metres.
    pub range_min: f32,
    /// Maximum valid range, metres.
    pub range_max: f32,
    /// Ranges, metres (REP-117 special values as described above).
    pub ranges: Vec<f32>,
}

impl LaserScan {
    /// Angle of beam `i`, radians, laser frame.
    #[inline]
    pub fn beam_angle(&self, i: usize) -> f64 {
        self.angle_min + i as f64 * self.angle_increment
    }

    /// Whether `r` is a valid return (finite and within limits).
    #[inline]
    pub fn is_return(&self, r: f32) -> bool {
        r.is_finite() && r >= self.range_min && r <= self.range_max
    }

    /// Appends the valid returns as points in the laser frame (metres).
    pub fn points_into(&self, out: &mut Vec<Vec2>) {
        for (i, &r) in self.ranges.iter().enumerate() {
            if self.is_return(r) {
                out.push(Vec2::from_angle(self.beam_angle(i)) * r as f64);
            }
        }
    }

    /// Shortest valid return, metres (`+inf` if none).
    pub fn min_range(&self) -> f32 {
        self.ranges
            .iter()
            .copied()
            .filter(|&r| self.is_return(r))
            .fold(f32::INFINITY, f32::min)
    }
}

/// Odometry: pose in the odom frame and velocity in the robot frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and sequence number.
    pub header: Header,
    /// Pose of base_link in the odom frame (metres, radians); drifts.
    pub pose: Pose2,
    /// Measured velocity, robot frame.
    pub twist: Twist,
}

/// A local elevation / traversability patch centred on the robot, standing in
/// for the paper's 3D LiDAR point cloud.
///
/// Cells are `resolution` metres square; cell `(row, col)` has its centre at
/// robot-frame `x = (col - (cells-1)/2) * resolution`,
/// `y = (row - (cells-1)/2) * resolution` (x forward, y left).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ElevationPatch {
    /// Stamp and sequence number.
    pub header: Header,
    /// Cell edge, metres.
    pub resolution: f64,
    /// Cells per side.
    pub cells: usize,
    /// Terrain height relative to the ground under the robot, metres, row-major.
    pub heights: Vec<f32>,
    /// Whether each cell is traversable (slope below the robot's limit and no
    /// obstacle), row-major.
    pub traversable: Vec<bool>,
}

impl ElevationPatch {
    /// Robot-frame centre of cell `(row, col)`, metres.
    #[inline]
    pub fn cell_center(&self, row: usize, col: usize) -> Vec2 {
        let h = (self.cells as f64 - 1.0) / 2.0;
        Vec2::new(
            (col as f64 - h) * self.resolution,
            (row as f64 - h) * self.resolution,
        )
    }
}

/// Everything the agent observes at one control step.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Observation {
    /// Simulation (or ROS) time, seconds since the episode started.
    pub time: f64,
    /// Latest 2D LiDAR scan.
    pub scan: LaserScan,
    /// Latest odometry.
    pub odom: Odometry,
    /// Latest elevation/traversability patch.
    pub elevation: ElevationPatch,
    /// Goal position in the odom frame, metres (fixed at reset).
    pub goal: Vec2,
    /// Latest landmark detections (updated at the detector's rate; compare
    /// `header.seq` to tell a new frame).
    pub detections: Detections,
    /// Latest camera frame (`None` when the source has no camera; updated at
    /// the camera's rate, compare `header.seq` to tell a new frame).
    pub image: Option<Image>,
}
