//! Core -> ROS 2: the node's commands and the simulator's sensors.

use crate::builtin_interfaces::Time;
use crate::geometry_msgs::{Quaternion, Transform, TransformStamped, Twist as RosTwist, Vector3};
use crate::nav_msgs::Odometry as RosOdometry;
use crate::rosgraph_msgs::Clock;
use crate::sensor_msgs::{Image as RosImage, LaserScan as RosScan};
use crate::std_msgs::Header as RosHeader;
use crate::Covariance;
use toponav_core::{Image, LaserScan, Odometry, Pose2, Twist};

/// A core twist as `geometry_msgs/Twist` (base_link: `linear.x` m/s,
/// `angular.z` rad/s).
pub fn twist_to_ros(t: Twist) -> RosTwist {
    RosTwist {
        linear: Vector3 {
            x: t.v,
            ..Default::default()
        },
        angular: Vector3 {
            z: t.w,
            ..Default::default()
        },
    }
}

/// A core scan as `sensor_msgs/LaserScan` in `frame`, stamped with its
/// header time; `scan_time_s` is the period between scans.
pub fn scan_to_ros(s: &LaserScan, frame: &str, scan_time_s: f64) -> RosScan {
    let n = s.ranges.len();
    RosScan {
        header: RosHeader::new(s.header.stamp, frame),
        angle_min: s.angle_min as f32,
        angle_max: (s.angle_min + (n.max(1) as f64 - 1.0) * s.angle_increment) as f32,
        angle_increment: s.angle_increment as f32,
        time_increment: 0.0,
        scan_time: scan_time_s as f32,
        range_min: s.range_min,
        range_max: s.range_max,
        ranges: s.ranges.clone(),
        intensities: Vec::new(),
    }
}

/// Core odometry as `nav_msgs/Odometry` (pose in `odom_frame`, twist in
/// `base_frame`), with a nominal diagonal covariance (planar
/// entries 0.01; z, roll and pitch 1e6: not measured).
pub fn odom_to_ros(o: &Odometry, odom_frame: &str, base_frame: &str) -> RosOdometry {
    let mut m = RosOdometry {
        header: RosHeader::new(o.header.stamp, odom_frame),
        child_frame_id: base_frame.to_string(),
        ..Default::default()
    };
    m.pose.pose.position.x = o.pose.x;
    m.pose.pose.position.y = o.pose.y;
    m.pose.pose.orientation = Quaternion::from_yaw(o.pose.theta);
    m.pose.covariance = Covariance::diagonal([0.01, 0.01, 1e6, 1e6, 1e6, 0.01]);
    m.twist.twist = twist_to_ros(o.twist);
    m.twist.covariance = Covariance::diagonal([0.01, 0.01, 1e6, 1e6, 1e6, 0.01]);
    m
}

/// The transform `parent -> child` placing `child` at `pose` in `parent`
/// (metres, radians), at `stamp_s` seconds.
pub fn transform(parent: &str, child: &str, pose: Pose2, stamp_s: f64) -> TransformStamped {
    TransformStamped {
        header: RosHeader::new(stamp_s, parent),
        child_frame_id: child.to_string(),
        transform: Transform {
            translation: Vector3 {
                x: pose.x,
                y: pose.y,
                z: 0.0,
            },
            rotation: Quaternion::from_yaw(pose.theta),
        },
    }
}

/// A static transform (`/tf_static`) `parent -> child` with translation
/// `xyz` (metres) and `yaw` (radians), stamped at time zero.
pub fn static_transform(parent: &str, child: &str, xyz: [f64; 3], yaw: f64) -> TransformStamped {
    let mut t = transform(parent, child, Pose2::new(xyz[0], xyz[1], yaw), 0.0);
    t.transform.translation.z = xyz[2];
    t
}

/// A core RGB8 image as `sensor_msgs/Image` (`rgb8`) in `frame`.
pub fn image_to_ros(img: &Image, frame: &str) -> RosImage {
    RosImage {
        header: RosHeader::new(img.header.stamp, frame),
        height: img.height,
        width: img.width,
        encoding: "rgb8".into(),
        is_bigendian: 0,
        step: img.width * 3,
        data: img.data.clone(),
    }
}

/// `/clock` at `t_s` seconds of simulated time.
pub fn clock(t_s: f64) -> Clock {
    Clock {
        clock: Time::from_secs_f64(t_s),
    }
}
