//! Core -> ROS 2 -> core round trips: what the simulator sends, the node
//! reads back unchanged.

use crate::convert::{
    clock, image_to_core, image_to_ros, odom_to_core, odom_to_ros, scan_to_core, scan_to_ros,
    static_transform, transform, twist_to_core, twist_to_ros,
};
use crate::params::FrameParams;
use toponav_core::Header;
use toponav_core::{Image, LaserScan, Odometry, Pose2, Twist};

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
    let back = odom_to_core(
        &odom_to_ros(&odom, &frames.odom, &frames.base_link),
        &frames,
        25,
    )
    .expect("valid");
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
