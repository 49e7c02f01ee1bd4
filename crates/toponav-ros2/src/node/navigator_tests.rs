//! The navigator's safety rule and goal handling, with real agents.

use super::*;
use toponav_core::Pose2;
use toponav_eval::methods::make_agent;
use toponav_eval::TopoNavConfig;

fn navigator(method: &str) -> Navigator {
    let cfg = TopoNavConfig::default();
    let agent = make_agent(method, &cfg, &toponav_eval::Models::new()).expect("agent");
    Navigator::new(
        agent,
        Perception::none(),
        NavigatorConfig {
            stale_timeout: Duration::from_millis(500),
            goal_radius: 0.5,
            dt: 0.1,
            seed: 1,
            elevation: NavigatorConfig::flat_patch(32, 0.25),
        },
    )
}

fn open_scan(stamp: f64, seq: u64) -> LaserScan {
    LaserScan {
        header: Header { stamp, seq },
        angle_min: -std::f64::consts::PI,
        angle_increment: std::f64::consts::PI / 180.0,
        range_min: 0.1,
        range_max: 30.0,
        ranges: vec![f32::INFINITY; 360],
    }
}

fn odom_at(x: f64, y: f64, stamp: f64) -> Odometry {
    Odometry {
        header: Header { stamp, seq: 0 },
        pose: Pose2::new(x, y, 0.0),
        twist: Twist::ZERO,
    }
}

#[test]
fn stops_without_data_and_waits_without_a_goal() {
    let mut n = navigator("dwa");
    let t = Instant::now();
    assert_eq!(n.tick(t), Command::Wait, "nothing arrived, nothing to stop");
    n.on_odom(odom_at(0.0, 0.0, 0.0), t);
    assert_eq!(n.tick(t), Command::Stop(StopReason::StaleScan));
    let mut n = navigator("dwa");
    n.on_scan(open_scan(0.1, 1), t);
    assert_eq!(n.tick(t), Command::Stop(StopReason::StaleOdom));
    n.on_odom(odom_at(0.0, 0.0, 0.1), t);
    assert_eq!(n.tick(t), Command::Wait, "no goal yet");
}

#[test]
fn drives_toward_the_goal_then_stops_when_data_goes_stale() {
    let mut n = navigator("dwa");
    let t = Instant::now();
    assert_eq!(n.on_goal(Vec2::new(5.0, 0.0)), GoalUpdate::New);
    let mut moving = false;
    for k in 0..20u64 {
        let now = t + Duration::from_millis(100 * k);
        n.on_scan(open_scan(0.1 * k as f64, k), now);
        n.on_odom(odom_at(0.0, 0.0, 0.1 * k as f64), now);
        match n.tick(now) {
            Command::Drive(c) => moving |= c.v > 0.05,
            other => panic!("expected a command, got {other:?}"),
        }
        assert_eq!(n.tick(now), Command::Wait, "one command per scan");
    }
    assert!(moving, "dwa drives toward a goal 5 m ahead in open space");
    let last = t + Duration::from_millis(1900);
    assert_eq!(
        n.tick(last + Duration::from_millis(400)),
        Command::Wait,
        "still fresh"
    );
    assert_eq!(
        n.tick(last + Duration::from_millis(600)),
        Command::Stop(StopReason::StaleScan)
    );
    // Fresh scans but stale odometry stop it too.
    let later = last + Duration::from_millis(700);
    n.on_scan(open_scan(2.6, 26), later);
    assert_eq!(n.tick(later), Command::Stop(StopReason::StaleOdom));
}

#[test]
fn reaching_the_goal_stops_and_a_new_goal_resumes() {
    let mut n = navigator("toponav-heuristic");
    let t = Instant::now();
    n.on_goal(Vec2::new(2.0, 0.0));
    n.on_scan(open_scan(1.0, 1), t);
    n.on_odom(odom_at(1.8, 0.0, 1.0), t);
    assert_eq!(n.tick(t), Command::Stop(StopReason::GoalReached));
    assert!(n.reached());
    n.on_scan(open_scan(1.1, 2), t);
    assert_eq!(n.tick(t), Command::Wait, "stays stopped at the goal");
    assert_eq!(n.on_goal(Vec2::new(2.0, 0.0)), GoalUpdate::Same);
    assert_eq!(n.on_goal(Vec2::new(-3.0, 0.0)), GoalUpdate::New);
    assert!(!n.reached());
    n.on_scan(open_scan(1.2, 3), t);
    assert!(matches!(n.tick(t), Command::Drive(_)));
    assert_eq!(n.goal(), Some(Vec2::new(-3.0, 0.0)));
    assert!(
        n.summary().topomap_json.is_some(),
        "the heuristic keeps a map"
    );
}

#[test]
fn images_without_a_detector_give_no_detections() {
    let mut n = navigator("dwa");
    assert_eq!(n.on_image(Image::new(8, 4)), None);
}

#[test]
fn scans_ten_times_faster_than_the_control_period_still_give_one_action_per_period() {
    let mut n = navigator("dwa");
    let t = Instant::now();
    n.on_odom(odom_at(0.0, 0.0, 0.0), t);
    assert_eq!(n.on_goal(Vec2::new(50.0, 0.0)), GoalUpdate::New);
    // 10 s of scans at 100 Hz (stamps 0.01 s apart), one tick per scan.
    let mut drives = 0;
    for k in 1..=1000u64 {
        let now = t + Duration::from_millis(10 * k);
        n.on_scan(open_scan(0.01 * k as f64, k), now);
        n.on_odom(odom_at(0.0, 0.0, 0.01 * k as f64), now);
        if let Command::Drive(_) = n.tick(now) {
            drives += 1;
        }
    }
    assert!((99..=101).contains(&drives), "{drives} actions in 10 s");
    // Scans at the nominal 10 Hz with +-20 ms of jitter: every one acted on.
    let mut n = navigator("dwa");
    n.on_odom(odom_at(0.0, 0.0, 0.0), t);
    n.on_goal(Vec2::new(50.0, 0.0));
    let mut drives = 0;
    for k in 1..=100u64 {
        let jitter = if k % 2 == 0 { 0.02 } else { -0.02 };
        let stamp = 0.1 * k as f64 + jitter;
        let now = t + Duration::from_secs_f64(stamp + 0.05);
        n.on_scan(open_scan(stamp, k), now);
        n.on_odom(odom_at(0.0, 0.0, stamp), now);
        if let Command::Drive(_) = n.tick(now) {
            drives += 1;
        }
    }
    assert_eq!(drives, 100);
}
