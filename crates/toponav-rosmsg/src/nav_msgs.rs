//! `nav_msgs`: `Odometry`.

use super::geometry_msgs::{PoseWithCovariance, TwistWithCovariance};
use super::ros_type;
use super::std_msgs::Header;
use serde::{Deserialize, Serialize};

/// `nav_msgs/Odometry`: pose in `header.frame_id` (odom), velocity in
/// `child_frame_id` (base_link).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and the pose's frame (`odom`).
    pub header: Header,
    /// The robot frame the twist is expressed in (`base_link`).
    pub child_frame_id: String,
    /// Pose of `child_frame_id` in `header.frame_id`, metres.
    pub pose: PoseWithCovariance,
    /// Velocity in `child_frame_id`, m/s and rad/s.
    pub twist: TwistWithCovariance,
}
ros_type!(Odometry, "nav_msgs", "Odometry", [Header, PoseWithCovariance, TwistWithCovariance], "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdr;

    #[test]
    fn odometry_layout_has_two_fixed_covariances() {
        let o = Odometry {
            header: Header::new(1.5, "odom"),
            child_frame_id: "base_link".into(),
            ..Default::default()
        };
        let b = cdr::encode(&o);
        // Header 17 -> pad 20; child frame 4 + 10 = 34 -> pad 40; pose 7 doubles + 36;
        // twist 6 doubles + 36.
        assert_eq!(b.len(), 40 + (7 + 36 + 6 + 36) * 8);
        assert_eq!(cdr::decode::<Odometry>(&b), o);
    }
}
