//! The node's DDS endpoints: what it subscribes to and publishes.

use crate::endpoints::{publisher, subscription};
use crate::msgs::geometry_msgs::{PointStamped, PoseStamped, Twist};
use crate::msgs::nav_msgs::Odometry;
use crate::msgs::sensor_msgs::{Image, LaserScan};
use crate::msgs::visualization_msgs::MarkerArray;
use crate::params::RosParams;
use crate::qos;
use anyhow::Result;
use ros2_client::{Node, Publisher, Subscription};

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
    pub graph: Publisher<MarkerArray>,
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
