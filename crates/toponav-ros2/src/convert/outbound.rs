//! Core -> ROS 2: the node's commands and the simulator's sensors.

use crate::msgs::builtin_interfaces::Time;
use crate::msgs::geometry_msgs::{
    Quaternion, Transform, TransformStamped, Twist as RosTwist, Vector3,
};
use crate::msgs::nav_msgs::Odometry as RosOdometry;
use crate::msgs::rosgraph_msgs::Clock;
use crate::msgs::sensor_msgs::{Image as RosImage, LaserScan as RosScan};
use crate::msgs::std_msgs::Header as RosHeader;
use crate::msgs::Covariance;
use crate::params::FrameParams;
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

/// Core odometry as `nav_msgs/Odometry` (pose in `frames.odom`, twist in
/// `frames.base_link`), with a nominal diagonal covariance (planar
/// entries 0.01; z, roll and pitch 1e6: not measured).
pub fn odom_to_ros(o: &Odometry, frames: &FrameParams) -> RosOdometry {
    let mut m = RosOdometry {
        header: RosHeader::new(o.header.stamp, &frames.odom),
        child_frame_id: frames.base_link.clone(),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convert::{image_to_core, odom_to_core, scan_to_core, twist_to_core};
    use toponav_core::Header;

    #[test]
    fn sim_messages_convert_back_to_what_they_came_from() {
        let frames = FrameParams::default();
        let scan = LaserScan {
            header: Header {
                stamp: 2.5,
                seq: 25,
            },
            angle_min: -std::f64::consts::PI,
            angle_increment: std::f64::consts::PI / 180.0,
            range_min: 0.1,
            range_max: 30.0,
            ranges: vec![4.0; 360],
        };
        let back = scan_to_core(&scan_to_ros(&scan, "laser", 0.1), &frames, 25).expect("valid");
        assert_eq!(back.ranges, scan.ranges);
        assert!((back.angle_increment - scan.angle_increment).abs() < 1e-7);
        assert!((back.header.stamp - 2.5).abs() < 1e-9);

        let odom = Odometry {
            header: Header {
                stamp: 2.5,
                seq: 25,
            },
            pose: Pose2::new(1.0, 2.0, -0.7),
            twist: Twist::new(0.4, 0.1),
        };
        let back = odom_to_core(&odom_to_ros(&odom, &frames), &frames, 25).expect("valid");
        assert!((back.pose.theta + 0.7).abs() < 1e-12);
        assert_eq!((back.pose.x, back.twist.v), (1.0, 0.4));

        let t = twist_to_core(&twist_to_ros(Twist::new(0.2, -0.3))).expect("finite");
        assert_eq!((t.v, t.w), (0.2, -0.3));

        let mut img = Image::new(4, 2);
        img.data[3] = 9;
        let back = image_to_core(&image_to_ros(&img, "camera"), 0).expect("valid");
        assert_eq!(back.data, img.data);

        let tf = transform("odom", "base_link", odom.pose, 2.5);
        assert_eq!(
            tf.transform.rotation.yaw().map(|y| (y + 0.7).abs() < 1e-12),
            Some(true)
        );
        assert_eq!(clock(1.25).clock.nanosec, 250_000_000);
        assert_eq!(
            static_transform("base_link", "laser", [0.1, 0.0, 0.2], 0.0)
                .transform
                .translation
                .z,
            0.2
        );
    }
}
