//! `std_msgs`: `Header`, `ColorRGBA`.

use super::builtin_interfaces::Time;
use super::ros_type;
use serde::{Deserialize, Serialize};

/// `std_msgs/Header`: stamp and coordinate frame of a message.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Header {
    /// When the data was taken (ROS time).
    pub stamp: Time,
    /// Coordinate frame the data is expressed in (REP-105 names: `odom`,
    /// `base_link`, `laser`, `map`).
    pub frame_id: String,
}
ros_type!(
    Header,
    "std_msgs",
    "Header",
    [Time],
    "builtin_interfaces/Time stamp\nstring frame_id"
);

impl Header {
    /// A header at `stamp` (seconds) in `frame`.
    pub fn new(stamp_s: f64, frame: &str) -> Self {
        Self {
            stamp: Time::from_secs_f64(stamp_s),
            frame_id: frame.to_string(),
        }
    }
}

/// `std_msgs/ColorRGBA`: a colour, each channel in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ColorRGBA {
    /// Red, 0..1.
    pub r: f32,
    /// Green, 0..1.
    pub g: f32,
    /// Blue, 0..1.
    pub b: f32,
    /// Opacity, 0..1 (1 = opaque).
    pub a: f32,
}
ros_type!(
    ColorRGBA,
    "std_msgs",
    "ColorRGBA",
    [],
    "float32 r\nfloat32 g\nfloat32 b\nfloat32 a"
);

impl ColorRGBA {
    /// An opaque colour.
    pub const fn rgb(r: f32, g: f32, b: f32) -> Self {
        Self { r, g, b, a: 1.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdr;

    #[test]
    fn header_layout_is_stamp_then_cdr_string() {
        let h = Header {
            stamp: Time { sec: 1, nanosec: 2 },
            frame_id: "odom".into(),
        };
        // int32 sec, uint32 nanosec, uint32 length (with NUL), bytes, NUL.
        let want = [
            1, 0, 0, 0, 2, 0, 0, 0, 5, 0, 0, 0, b'o', b'd', b'o', b'm', 0,
        ];
        assert_eq!(cdr::encode(&h), want);
        assert_eq!(cdr::decode::<Header>(&want), h);
    }
}
