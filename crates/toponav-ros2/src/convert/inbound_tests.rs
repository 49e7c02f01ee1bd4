//! Inbound conversions: good messages convert, malformed ones are refused
//! with the field named.

use super::*;
use crate::msgs::geometry_msgs::{Point, Pose, PoseStamped, Quaternion, Twist as RosTwist};
use crate::msgs::nav_msgs::Odometry as RosOdometry;
use crate::msgs::sensor_msgs::{Image as RosImage, LaserScan as RosScan};
use crate::msgs::std_msgs::Header as RosHeader;

fn frames() -> FrameParams {
    FrameParams::default()
}

fn scan(n: usize) -> RosScan {
    let inc = 2.0 * std::f32::consts::PI / n as f32;
    RosScan {
        header: RosHeader::new(3.5, "laser"),
        angle_min: -std::f32::consts::PI,
        angle_max: -std::f32::consts::PI + (n as f32 - 1.0) * inc,
        angle_increment: inc,
        scan_time: 0.1,
        range_min: 0.1,
        range_max: 30.0,
        ranges: vec![5.0; n],
        ..Default::default()
    }
}

fn odom() -> RosOdometry {
    let mut o = RosOdometry {
        header: RosHeader::new(1.0, "odom"),
        child_frame_id: "base_link".into(),
        ..Default::default()
    };
    o.pose.pose = Pose {
        position: Point::xy(1.0, -2.0),
        orientation: Quaternion::from_yaw(0.5),
    };
    o.twist.twist.linear.x = 0.3;
    o.twist.twist.angular.z = -0.1;
    o
}

#[test]
fn a_good_scan_converts_with_rep117_values_kept() {
    let mut m = scan(360);
    m.ranges[0] = f32::INFINITY;
    m.ranges[1] = f32::NEG_INFINITY;
    m.ranges[2] = f32::NAN;
    let s = scan_to_core(&m, &frames(), 7).expect("valid");
    assert_eq!(s.header.seq, 7);
    assert!((s.header.stamp - 3.5).abs() < 1e-9);
    assert_eq!(s.ranges.len(), 360);
    assert!(s.ranges[2].is_nan());
    assert!((s.angle_min + std::f64::consts::PI).abs() < 1e-6);
    assert_eq!(s.min_range(), 5.0);
    // base_link is accepted too.
    let mut m = scan(10);
    m.header.frame_id = "base_link".into();
    assert!(scan_to_core(&m, &frames(), 0).is_ok());
}

#[test]
fn malformed_scans_are_refused_naming_the_field() {
    let field = |m: &RosScan| scan_to_core(m, &frames(), 0).expect_err("malformed").field;
    let mut m = scan(360);
    m.ranges.clear();
    assert_eq!(field(&m), "ranges");
    let mut m = scan(360);
    m.ranges.truncate(200); // angle_max no longer fits the count
    assert_eq!(field(&m), "ranges");
    let mut m = scan(360);
    m.intensities = vec![1.0; 10];
    assert_eq!(field(&m), "intensities");
    let mut m = scan(360);
    m.angle_increment = f32::NAN;
    assert_eq!(field(&m), "angle_increment");
    let mut m = scan(360);
    m.angle_increment = 0.0;
    assert_eq!(field(&m), "angle_increment");
    let mut m = scan(360);
    m.angle_min = f32::INFINITY;
    assert_eq!(field(&m), "angle_min");
    let mut m = scan(360);
    m.range_max = 0.05;
    assert_eq!(field(&m), "range_min/range_max");
    let mut m = scan(360);
    m.header.frame_id = "camera".into();
    assert_eq!(field(&m), "header.frame_id");
    let mut m = scan(360);
    m.header.stamp.nanosec = 2_000_000_000;
    assert_eq!(field(&m), "header.stamp");
    let mut m = scan(4);
    m.angle_increment = 3.0;
    m.angle_max = m.angle_min + 9.0;
    assert_eq!(field(&m), "angle_increment", "more than a full turn");
}

#[test]
fn odometry_converts_and_bad_poses_are_refused() {
    let o = odom_to_core(&odom(), &frames(), 3).expect("valid");
    assert_eq!(o.header.seq, 3);
    assert!((o.pose.x - 1.0).abs() < 1e-12 && (o.pose.y + 2.0).abs() < 1e-12);
    assert!((o.pose.theta - 0.5).abs() < 1e-12);
    assert_eq!((o.twist.v, o.twist.w), (0.3, -0.1));
    let field = |m: &RosOdometry| odom_to_core(m, &frames(), 0).expect_err("bad").field;
    let mut m = odom();
    m.pose.pose.position.x = f64::NAN;
    assert_eq!(field(&m), "pose.pose.position");
    let mut m = odom();
    m.pose.pose.orientation = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 0.0,
    };
    assert_eq!(field(&m), "pose.pose.orientation");
    let mut m = odom();
    m.pose.pose.orientation.z = f64::INFINITY;
    assert_eq!(field(&m), "pose.pose.orientation");
    let mut m = odom();
    m.twist.twist.linear.x = f64::NAN;
    assert_eq!(field(&m), "twist.twist.linear.x");
    let mut m = odom();
    m.header.frame_id = "map".into();
    assert_eq!(field(&m), "header.frame_id");
    let mut m = odom();
    m.child_frame_id = "laser".into();
    assert_eq!(field(&m), "child_frame_id");
    let mut m = odom();
    m.child_frame_id.clear();
    assert!(
        odom_to_core(&m, &frames(), 0).is_ok(),
        "empty child frame is base_link"
    );
}

#[test]
fn goals_in_odom_and_map_frames() {
    let goal = |frame: &str, x: f64| PoseStamped {
        header: RosHeader::new(0.0, frame),
        pose: Pose {
            position: Point::xy(x, 2.0),
            orientation: Quaternion::from_yaw(0.0),
        },
    };
    let (g, how) = goal_to_core(&goal("odom", 4.0), &frames(), true).expect("odom goal");
    assert_eq!((g.x, g.y, how), (4.0, 2.0, GoalFrame::Odom));
    let (_, how) = goal_to_core(&goal("map", 4.0), &frames(), true).expect("map goal");
    assert_eq!(how, GoalFrame::MapAsOdom);
    let e = goal_to_core(&goal("map", 4.0), &frames(), false).expect_err("refused");
    assert_eq!(e.field, "header.frame_id");
    let e = goal_to_core(&goal("base_link", 4.0), &frames(), true).expect_err("refused");
    assert!(e.reason.contains("odom"), "{e}");
    let e = goal_to_core(&goal("odom", f64::NAN), &frames(), true).expect_err("NaN");
    assert_eq!(e.field, "pose.position.x");
    assert!(goal_to_core(&goal("odom", 1e9), &frames(), true).is_err());
}

#[test]
fn twists_must_be_finite() {
    let mut t = RosTwist::default();
    t.linear.x = 0.5;
    t.angular.z = 0.2;
    let c = twist_to_core(&t).expect("finite");
    assert_eq!((c.v, c.w), (0.5, 0.2));
    t.angular.z = f64::NAN;
    assert_eq!(twist_to_core(&t).expect_err("NaN").field, "angular.z");
}

#[test]
fn images_convert_from_common_encodings() {
    let img = |enc: &str, ch: u32, data: Vec<u8>| RosImage {
        header: RosHeader::new(0.0, "camera"),
        width: 2,
        height: 1,
        encoding: enc.into(),
        step: 2 * ch,
        data,
        ..Default::default()
    };
    let rgb = image_to_core(&img("rgb8", 3, vec![1, 2, 3, 4, 5, 6]), 1).expect("rgb8");
    assert_eq!(rgb.data, vec![1, 2, 3, 4, 5, 6]);
    assert_eq!((rgb.width, rgb.height, rgb.header.seq), (2, 1, 1));
    let bgr = image_to_core(&img("bgr8", 3, vec![3, 2, 1, 6, 5, 4]), 0).expect("bgr8");
    assert_eq!(bgr.data, vec![1, 2, 3, 4, 5, 6]);
    let bgra = image_to_core(&img("bgra8", 4, vec![3, 2, 1, 9, 6, 5, 4, 9]), 0).expect("bgra8");
    assert_eq!(bgra.data, vec![1, 2, 3, 4, 5, 6]);
    let mono = image_to_core(&img("mono8", 1, vec![7, 8]), 0).expect("mono8");
    assert_eq!(mono.data, vec![7, 7, 7, 8, 8, 8]);
    // Row padding (step > width * channels) is skipped.
    let mut padded = img("rgb8", 3, vec![1, 2, 3, 4, 5, 6, 0, 0]);
    padded.step = 8;
    assert_eq!(image_to_core(&padded, 0).expect("padded").data.len(), 6);
    let field = |m: &RosImage| image_to_core(m, 0).expect_err("bad").field;
    assert_eq!(field(&img("rgb8", 3, vec![1, 2, 3])), "data");
    assert_eq!(field(&img("yuv422", 2, vec![0; 4])), "encoding");
    let mut short_step = img("rgb8", 3, vec![0; 6]);
    short_step.step = 5;
    assert_eq!(field(&short_step), "step");
    let mut empty = img("rgb8", 3, vec![]);
    empty.width = 0;
    assert_eq!(field(&empty), "width/height");
}
