//! `tf2_msgs`: `TFMessage` (the `/tf` and `/tf_static` topics).

use super::geometry_msgs::TransformStamped;
use super::ros_type;
use serde::{Deserialize, Serialize};

/// `tf2_msgs/TFMessage`: a batch of transforms.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TFMessage {
    /// The transforms (parent `header.frame_id` -> `child_frame_id`).
    pub transforms: Vec<TransformStamped>,
}
ros_type!(
    TFMessage,
    "tf2_msgs",
    "TFMessage",
    [TransformStamped],
    "geometry_msgs/TransformStamped[] transforms"
);
