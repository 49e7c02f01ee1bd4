//! The node's DDS endpoints: what it subscribes to and publishes.

use crate::endpoints::{publisher, subscription};
use crate::msgs::geometry_msgs::{PointStamped, PoseStamped, Twist};
use crate::msgs::nav_msgs::Odometry;
use crate::msgs::sensor_msgs::{Image, LaserScan};
use crate::params::RosParams;
use crate::qos;
use anyhow::Result;
use ros2_client::{Node, Publisher, Subscription};

/// The `/toponav/graph` message of this build's ROS 2 release: Jazzy's
/// `visualization_msgs/MarkerArray`, or with `--features humble` Humble's
/// (which lacks the marker fields Iron added).
#[cfg(not(feature = "humble"))]
pub type GraphMarkers = crate::msgs::visualization_msgs::MarkerArray;
/// The `/toponav/graph` message of this build's ROS 2 release (Humble's
/// `visualization_msgs/MarkerArray`).
#[cfg(feature = "humble")]
pub type GraphMarkers = crate::msgs::humble::MarkerArray;

/// The map's markers in this build's layout.
pub fn graph_message(m: crate::msgs::visualization_msgs::MarkerArray) -> GraphMarkers {
    #[cfg(feature = "humble")]
    return GraphMarkers::from(&m);
    #[cfg(not(feature = "humble"))]
    m
}

/// Subscriptions and publishers of `toponav-ros2 node`.
pub struct NodeIo {
    /// `/scan` in.
    pub scan: Subscription<LaserScan>,
    /// `/odom` in.
    pub odom: Subscription<Odometry>,
    /// `/goal_pose` in.
    pub goal: Subscription<PoseStamped>,
    /// `/camera/image_raw` in (when `node.use_camera`).
    pub image: Option<Subscription<Image>>,
    /// `/cmd_vel` out.
    pub cmd_vel: Publisher<Twist>,
    /// `/toponav/graph` out.
    pub graph: Publisher<GraphMarkers>,
    /// `/toponav/subgoal` out.
    pub subgoal: Publisher<PointStamped>,
}

impl NodeIo {
    /// Creates the endpoints on `node` with the topic names of `p`.
    pub fn new(node: &mut Node, p: &RosParams) -> Result<Self> {
        let t = &p.topics;
        Ok(Self {
            scan: subscription(node, "topics.scan", &t.scan, qos::sensor_in())?,
            odom: subscription(node, "topics.odom", &t.odom, qos::sensor_in())?,
            goal: subscription(node, "topics.goal", &t.goal, qos::goal_in())?,
            image: if p.node.use_camera {
                Some(subscription(
                    node,
                    "topics.image",
                    &t.image,
                    qos::sensor_in(),
                )?)
            } else {
                None
            },
            cmd_vel: publisher(node, "topics.cmd_vel", &t.cmd_vel, qos::reliable_out(10))?,
            graph: publisher(node, "topics.graph", &t.graph, qos::latched_out())?,
            subgoal: publisher(node, "topics.subgoal", &t.subgoal, qos::reliable_out(1))?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msgs::{cdr, humble, visualization_msgs as jazzy};
    use ros2_client::distributions::{RosDistro, COMPILED_ROS_DISTRO};
    use toponav_core::{AgentSummary, Vec2};

    /// `/toponav/graph` carries the marker layout of the release that
    /// ros2-client was built for, and that layout only.
    #[test]
    fn graph_markers_follow_the_compiled_ros_release() {
        let s = AgentSummary {
            nodes: vec![(Vec2::new(1.0, 2.0), "landmark".into())],
            subgoals: vec![Vec2::new(2.0, 2.0)],
            ..Default::default()
        };
        let m = crate::node::markers::graph_markers(&s, Some(Vec2::new(3.0, 0.0)), "odom", 1.0);
        let bytes = cdr::to_body(&graph_message(m.clone())).expect("encodes");
        let as_humble = cdr::from_body::<humble::MarkerArray>(&bytes);
        let as_jazzy = cdr::from_body::<jazzy::MarkerArray>(&bytes);
        if cfg!(feature = "humble") {
            assert_eq!(COMPILED_ROS_DISTRO, RosDistro::Humble);
            assert_eq!(
                as_humble.expect("a Humble array"),
                humble::MarkerArray::from(&m)
            );
            assert!(as_jazzy.map(|a| a != m).unwrap_or(true));
        } else {
            assert_eq!(COMPILED_ROS_DISTRO, RosDistro::Jazzy);
            assert_eq!(as_jazzy.expect("a Jazzy array"), m);
            assert!(as_humble
                .map(|a| a != humble::MarkerArray::from(&m))
                .unwrap_or(true));
        }
    }
}
