//! `sensor_msgs`: `LaserScan`, `Image`, `CompressedImage`.

use super::ros_type;
use super::serde_helpers::bytes;
use super::std_msgs::Header;
use serde::{Deserialize, Serialize};

/// `sensor_msgs/LaserScan`: one planar scan (REP-117 range semantics).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LaserScan {
    /// Acquisition time of the first ray; frame of the laser (`laser`).
    pub header: Header,
    /// Angle of the first ray, radians, laser frame (0 = forward, CCW).
    pub angle_min: f32,
    /// Angle of the last ray, radians.
    pub angle_max: f32,
    /// Angle between rays, radians.
    pub angle_increment: f32,
    /// Time between rays, seconds.
    pub time_increment: f32,
    /// Time between scans, seconds.
    pub scan_time: f32,
    /// Minimum valid range, metres.
    pub range_min: f32,
    /// Maximum valid range, metres.
    pub range_max: f32,
    /// Ranges, metres (`+inf` no return, `-inf` too close, `NaN` invalid).
    pub ranges: Vec<f32>,
    /// Intensities, device units (empty or one per range).
    pub intensities: Vec<f32>,
}
ros_type!(LaserScan, "sensor_msgs", "LaserScan", [Header], "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\nfloat32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\nfloat32[] ranges\nfloat32[] intensities");

/// `sensor_msgs/Image`: an uncompressed image.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Image {
    /// Acquisition time; frame of the camera's optical centre.
    pub header: Header,
    /// Rows, pixels.
    pub height: u32,
    /// Columns, pixels.
    pub width: u32,
    /// Pixel encoding (`rgb8`, `bgr8`, `rgba8`, `bgra8`, `mono8`, ...).
    pub encoding: String,
    /// Whether multi-byte channels are big endian (0 or 1).
    pub is_bigendian: u8,
    /// Row length, bytes.
    pub step: u32,
    /// `step * height` bytes, row-major.
    #[serde(with = "bytes")]
    pub data: Vec<u8>,
}
ros_type!(Image, "sensor_msgs", "Image", [Header], "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data");

/// `sensor_msgs/CompressedImage` (used inside `visualization_msgs/Marker`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Acquisition time and frame.
    pub header: Header,
    /// Compression format (`jpeg`, `png`).
    pub format: String,
    /// The compressed bytes.
    #[serde(with = "bytes")]
    pub data: Vec<u8>,
}
ros_type!(
    CompressedImage,
    "sensor_msgs",
    "CompressedImage",
    [Header],
    "std_msgs/Header header\nstring format\nuint8[] data"
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdr;

    #[test]
    fn laser_scan_layout() {
        let s = LaserScan {
            header: Header::new(0.0, "laser"),
            angle_min: -1.0,
            angle_max: 1.0,
            angle_increment: 1.0,
            time_increment: 0.0,
            scan_time: 0.1,
            range_min: 0.1,
            range_max: 30.0,
            ranges: vec![1.0, f32::INFINITY, f32::NAN],
            intensities: vec![],
        };
        let b = cdr::encode(&s);
        // Header 8 + 4 + 6 = 18 -> pad to 20; 7 floats = 28 -> 48;
        // ranges: length 4 + 12 = 64; intensities: length 4 = 68.
        assert_eq!(b.len(), 68);
        assert_eq!(&b[20..24], &(-1.0f32).to_le_bytes());
        assert_eq!(&b[48..52], &3u32.to_le_bytes());
        let back: LaserScan = cdr::decode(&b);
        assert_eq!(back.ranges.len(), 3);
        assert!(back.ranges[2].is_nan());
        assert_eq!(back.header, s.header);
    }

    #[test]
    fn image_layout() {
        let img = Image {
            header: Header::new(0.0, "camera"),
            height: 1,
            width: 2,
            encoding: "rgb8".into(),
            is_bigendian: 0,
            step: 6,
            data: vec![1, 2, 3, 4, 5, 6],
        };
        let b = cdr::encode(&img);
        // Header 8 + 4 + 7 = 19 -> pad 20; h, w = 28; "rgb8" 4 + 5 = 37;
        // is_bigendian = 38 -> pad 40; step = 44; data 4 + 6 = 54.
        assert_eq!(b.len(), 54);
        assert_eq!(cdr::decode::<Image>(&b), img);
    }
}
