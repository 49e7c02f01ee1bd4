//! Conversions between ROS 2 messages ([`crate::msgs`]) and TopoNav's core
//! types (the outbound ones live in `toponav_rosmsg::outbound`, without DDS). Inbound conversions validate: a malformed message (non-finite
//! pose, wrong array lengths, unknown frame, ...) becomes a [`Malformed`]
//! error, which the node logs and drops.

mod inbound;
#[cfg(test)]
mod round_trip_tests;

pub use inbound::{
    goal_to_core, image_to_core, odom_to_core, scan_to_core, twist_to_core, GoalFrame,
    MAX_IMAGE_SIDE, MAX_SCAN_BEAMS,
};
pub use toponav_rosmsg::outbound::{
    clock, image_to_ros, odom_to_ros, scan_to_ros, static_transform, transform, twist_to_ros,
};

/// Why an incoming message was dropped: the field and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Malformed {
    /// Field path inside the message, for example `pose.pose.orientation`.
    pub field: String,
    /// What is wrong.
    pub reason: String,
}

impl Malformed {
    /// A malformed `field` because of `reason`.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

impl std::fmt::Display for Malformed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.reason)
    }
}

impl std::error::Error for Malformed {}
