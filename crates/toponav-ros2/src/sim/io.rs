//! The sim's DDS endpoints: sensors, clock and transforms out, `/cmd_vel` in.

use crate::endpoints::{publisher, subscription};
use crate::msgs::geometry_msgs::{PoseStamped, Twist};
use crate::msgs::nav_msgs::Odometry;
use crate::msgs::rosgraph_msgs::Clock;
use crate::msgs::sensor_msgs::{Image, LaserScan};
use crate::msgs::tf2_msgs::TFMessage;
use crate::params::RosParams;
use crate::qos;
use anyhow::Result;
use ros2_client::{Node, Publisher, Subscription};

/// Publishers and the subscription of `toponav-ros2 sim`.
pub struct SimIo {
    /// `/scan` out.
    pub scan: Publisher<LaserScan>,
    /// `/odom` out.
    pub odom: Publisher<Odometry>,
    /// `/clock` out.
    pub clock: Publisher<Clock>,
    /// `/tf` out: `map -> odom` (ground truth) and `odom -> base_link`.
    pub tf: Publisher<TFMessage>,
    /// `/tf_static` out: `base_link -> laser`, `base_link -> camera`.
    pub tf_static: Publisher<TFMessage>,
    /// `/camera/image_raw` out (with `sim.camera`).
    pub image: Option<Publisher<Image>>,
    /// `/goal_pose` out (with `sim.publish_goal`).
    pub goal: Option<Publisher<PoseStamped>>,
    /// `/cmd_vel` in.
    pub cmd_vel: Subscription<Twist>,
}

impl SimIo {
    /// Creates the endpoints on `node` with the topic names of `p`.
    pub fn new(node: &mut Node, p: &RosParams) -> Result<Self> {
        let t = &p.topics;
        Ok(Self {
            scan: publisher(node, "topics.scan", &t.scan, qos::reliable_out(5))?,
            odom: publisher(node, "topics.odom", &t.odom, qos::reliable_out(5))?,
            clock: publisher(node, "topics.clock", &t.clock, qos::reliable_out(1))?,
            tf: publisher(node, "topics.tf", &t.tf, qos::reliable_out(10))?,
            tf_static: publisher(node, "topics.tf_static", &t.tf_static, qos::latched_out())?,
            image: if p.sim.camera {
                Some(publisher(
                    node,
                    "topics.image",
                    &t.image,
                    qos::reliable_out(2),
                )?)
            } else {
                None
            },
            goal: if p.sim.publish_goal {
                Some(publisher(
                    node,
                    "topics.goal",
                    &t.goal,
                    qos::reliable_out(1),
                )?)
            } else {
                None
            },
            cmd_vel: subscription(node, "topics.cmd_vel", &t.cmd_vel, qos::sensor_in())?,
        })
    }
}
