//! The node under load and faults (loopback only, 60 s): `toponav-ros2
//! node` (DWA, camera on) gets `/scan` at 10 times its nominal rate, a
//! flood of malformed messages on every input topic (scans of wrong
//! lengths, NaN and inverted limits, odometry with NaN poses, goals with
//! NaN or absurd coordinates, images of unknown encodings and absurd
//! sizes), and its scan and odometry publisher stalls for 3 s and resumes.
//! Through all of it the node must not crash, must command zero within the
//! stale timeout of the stall, must never leave `/cmd_vel` silent for more
//! than 3 control periods, and its memory must stay flat. It prints the
//! command rate, the longest gap and the memory figures.

mod common;

use common::{scratch, CmdVelProbe, Proc};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use toponav_core::{Header, LaserScan, Odometry, Pose2, Twist};
use toponav_ros2::convert::{odom_to_ros, scan_to_ros};
use toponav_ros2::endpoints::{publish, publisher};
use toponav_ros2::msgs::geometry_msgs::PoseStamped;
use toponav_ros2::msgs::nav_msgs::Odometry as RosOdometry;
use toponav_ros2::msgs::sensor_msgs::{Image, LaserScan as RosScan};
use toponav_ros2::msgs::std_msgs::Header as RosHeader;
use toponav_ros2::params::FrameParams;
use toponav_ros2::participant::{self, Interfaces};
use toponav_ros2::qos;

const DOMAIN: u16 = 177;
const RUN: Duration = Duration::from_secs(60);
/// The valid scan and odometry stream stops here for `STALL`.
const STALL_AT: Duration = Duration::from_secs(30);
const STALL: Duration = Duration::from_secs(3);

fn wall_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// An open 360-beam scan at `stamp`.
fn scan(stamp: f64, frames: &FrameParams) -> RosScan {
    let s = LaserScan {
        header: Header { stamp, seq: 0 },
        angle_min: -std::f64::consts::PI,
        angle_increment: std::f64::consts::TAU / 360.0,
        range_min: 0.1,
        range_max: 30.0,
        ranges: vec![8.0; 360],
    };
    scan_to_ros(&s, &frames.laser, 0.01)
}

fn odom(stamp: f64, frames: &FrameParams) -> RosOdometry {
    odom_to_ros(
        &Odometry {
            header: Header { stamp, seq: 0 },
            pose: Pose2::new(0.0, 0.0, 0.0),
            twist: Twist::ZERO,
        },
        &frames.odom,
        &frames.base_link,
    )
}

fn goal(x: f64, y: f64, frames: &FrameParams) -> PoseStamped {
    let mut g = PoseStamped {
        header: RosHeader::new(wall_s(), &frames.odom),
        ..Default::default()
    };
    g.pose.position.x = x;
    g.pose.position.y = y;
    g.pose.orientation.w = 1.0;
    g
}

/// Malformed message `k` of each kind.
fn bad_scan(k: usize, frames: &FrameParams) -> RosScan {
    let mut m = scan(wall_s(), frames);
    match k % 6 {
        0 => m.ranges.clear(),
        1 => m.ranges = vec![f32::NAN; 200_000],
        2 => m.angle_increment = f32::NAN,
        3 => (m.range_min, m.range_max) = (30.0, 0.1),
        4 => m.intensities = vec![1.0; 7],
        _ => m.header.frame_id = "elsewhere".into(),
    }
    m
}

fn bad_odom(k: usize, frames: &FrameParams) -> RosOdometry {
    let mut m = odom(wall_s(), frames);
    match k % 4 {
        0 => m.pose.pose.position.x = f64::NAN,
        1 => m.pose.pose.orientation.w = f64::INFINITY,
        2 => m.pose.pose.position.y = 1e300,
        _ => m.header.frame_id = "nowhere".into(),
    }
    m
}

fn bad_goal(k: usize, frames: &FrameParams) -> PoseStamped {
    match k % 3 {
        0 => goal(f64::NAN, 0.0, frames),
        1 => goal(1e300, -1e300, frames),
        _ => {
            let mut g = goal(3.0, 3.0, frames);
            g.header.frame_id = "unknown_frame".into();
            g
        }
    }
}

fn bad_image(k: usize) -> Image {
    let mut m = Image {
        header: RosHeader::new(wall_s(), "camera"),
        height: 4,
        width: 4,
        encoding: "rgb8".into(),
        is_bigendian: 0,
        step: 12,
        data: vec![0; 48],
    };
    match k % 4 {
        0 => m.encoding = "yuv-strange".into(),
        1 => (m.width, m.height) = (1 << 30, 1 << 30),
        2 => m.data.truncate(5),
        _ => m.step = 0,
    }
    m
}

/// Publishes for `RUN` on `DOMAIN`: valid scans at 100 Hz and odometry at
/// 50 Hz (both paused during the stall), one goal, and malformed messages
/// on every input topic.
fn publish_load(stop: Arc<AtomicBool>) {
    let ctx = participant::context(DOMAIN, &Interfaces::LoopbackOnly).expect("context");
    let mut node = participant::node(&ctx, "load_test").expect("node");
    let frames = FrameParams::default();
    let scans = publisher::<RosScan>(&mut node, "scan", "/scan", qos::reliable_out(5)).unwrap();
    let odoms = publisher::<RosOdometry>(&mut node, "odom", "/odom", qos::reliable_out(5)).unwrap();
    let goals =
        publisher::<PoseStamped>(&mut node, "goal", "/goal_pose", qos::latched_out()).unwrap();
    let images = publisher::<Image>(
        &mut node,
        "image",
        "/camera/image_raw",
        qos::reliable_out(2),
    )
    .unwrap();
    let t0 = Instant::now();
    let mut k = 0usize;
    let mut goal_sent = false;
    while !stop.load(Ordering::Relaxed) && t0.elapsed() < RUN + Duration::from_secs(2) {
        let now = t0.elapsed();
        let stalled = now >= STALL_AT && now < STALL_AT + STALL;
        if !stalled {
            publish(&scans, scan(wall_s(), &frames), |_| ());
            if k.is_multiple_of(2) {
                publish(&odoms, odom(wall_s(), &frames), |_| ());
            }
        }
        if !goal_sent && now > Duration::from_millis(500) {
            publish(&goals, goal(40.0, 0.0, &frames), |_| ());
            goal_sent = true;
        }
        if k % 2 == 1 {
            publish(&scans, bad_scan(k / 2, &frames), |_| ());
            publish(&odoms, bad_odom(k / 2, &frames), |_| ());
        }
        if k % 10 == 5 {
            publish(&goals, bad_goal(k / 10, &frames), |_| ());
            publish(&images, bad_image(k / 10), |_| ());
        }
        k += 1;
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Resident memory of process `pid`, KiB.
fn rss_kib(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse().ok())
        })
        .unwrap_or(0)
}

#[test]
fn the_node_survives_a_flood_a_fast_scan_and_a_stall() {
    let dir = scratch("load");
    let mut node = Proc::spawn(
        &[
            "node",
            "--domain-id",
            &DOMAIN.to_string(),
            "--method",
            "dwa",
        ],
        dir.join("node.log"),
    );
    let pid = node.child.id();
    let probe = CmdVelProbe::new(DOMAIN);
    let stop = Arc::new(AtomicBool::new(false));
    let load = {
        let stop = stop.clone();
        std::thread::spawn(move || publish_load(stop))
    };
    let t0 = Instant::now();
    assert!(
        probe.wait_nonzero(Duration::from_secs(20)),
        "the node never drove\n{}",
        node.log()
    );
    let started = t0.elapsed();
    let mut cmds = Vec::new();
    let mut rss = Vec::new();
    while t0.elapsed() < RUN {
        cmds.extend(probe.collect(Duration::from_secs(1)));
        rss.push((t0.elapsed().as_secs_f64(), rss_kib(pid)));
        assert!(
            matches!(node.child.try_wait(), Ok(None)),
            "the node died\n{}",
            node.log()
        );
    }
    stop.store(true, Ordering::Relaxed);
    load.join().expect("publisher thread");
    // The node's control period (`sim.robot.dt`) and stale timeout, as it
    // runs them (defaults).
    let period = toponav_eval::TopoNavConfig::default().sim.robot.limits.dt;
    let stale_s = toponav_ros2::params::RosParams::default()
        .node
        .stale_timeout_s;
    let at = |c: &(Instant, f64, f64)| c.0.duration_since(t0).as_secs_f64();
    // Never silent for more than 3 control periods (5 ms polling slack).
    let gap = cmds
        .windows(2)
        .map(|w| w[1].0.duration_since(w[0].0).as_secs_f64())
        .fold(0.0, f64::max);
    // Zero within the stale timeout of the stall, zero through it, driving after it.
    let (s0, s1) = (STALL_AT.as_secs_f64(), (STALL_AT + STALL).as_secs_f64());
    let first_zero = cmds
        .iter()
        .find(|c| at(c) > s0 && c.1 == 0.0 && c.2 == 0.0)
        .map(|c| at(c) - s0);
    let moving_in_stall = cmds
        .iter()
        .filter(|c| at(c) > s0 + stale_s + 0.3 && at(c) < s1 && (c.1 != 0.0 || c.2 != 0.0))
        .count();
    let drives_after = cmds
        .iter()
        .any(|c| at(c) > s1 && at(c) < s1 + 2.0 && c.1.abs() + c.2.abs() > 0.0);
    // The command rate while driving (before the stall, after warm-up).
    let (w0, w1) = (started.as_secs_f64() + 2.0, s0 - 1.0);
    let n = cmds.iter().filter(|c| at(c) >= w0 && at(c) < w1).count();
    let rate = n as f64 / (w1 - w0);
    let early = rss.iter().find(|r| r.0 >= 10.0).map_or(0, |r| r.1);
    let late = rss.last().map_or(0, |r| r.1);
    eprintln!(
        "load test: {} commands, rate {rate:.2} Hz while driving (nominal {:.0}), longest gap {:.3} s, \
         first zero {first_zero:?} s after the stall, RSS {early} KiB at 10 s, {late} KiB at {:.0} s",
        cmds.len(),
        1.0 / period,
        gap,
        rss.last().map_or(0.0, |r| r.0)
    );
    let every10: Vec<String> = rss
        .iter()
        .step_by(10)
        .map(|r| format!("{:.0} s {} KiB", r.0, r.1))
        .collect();
    eprintln!("node RSS: {}", every10.join(", "));
    assert!(gap <= 3.0 * period + 0.05, "/cmd_vel silent for {gap:.3} s");
    let fz = first_zero.expect("a zero command in the stall");
    assert!(fz <= stale_s + 0.3, "zero only {fz:.2} s into the stall");
    assert_eq!(moving_in_stall, 0, "non-zero commands on stale data");
    assert!(drives_after, "the node did not drive again after the stall");
    assert!(
        (5.0..=15.0).contains(&rate),
        "command rate {rate:.2} Hz with scans at 100 Hz"
    );
    // Flat once warm: allocator and DDS buffers fill up in the first half
    // minute and around the stall (the flood's 800 KB scans, the burst on
    // resuming; one step of about 6 MB, seen anywhere from 30 to 45 s),
    // then nothing grows: the peak of the last 15 s is that of 15-45 s.
    let peak = |lo: f64, hi: f64| {
        rss.iter()
            .filter(|r| r.0 >= lo && r.0 < hi)
            .map(|r| r.1)
            .max()
            .unwrap_or(0)
    };
    let (warm, last) = (peak(15.0, 45.0), peak(45.0, f64::INFINITY));
    assert!(
        late <= early + 16 * 1024 && last <= warm + 2 * 1024,
        "memory grew from {early} KiB (10 s) and a peak of {warm} KiB (15-45 s) to {last} KiB"
    );
    let log = node.log();
    for what in [
        "malformed LaserScan",
        "malformed Odometry",
        "no /scan for 0.5 s",
    ] {
        assert!(log.contains(what), "node log lacks `{what}`:\n{log}");
    }
    node.term();
    let status = node.wait(Duration::from_secs(10)).expect("the node exits");
    assert!(status.success(), "{status:?}\n{}", node.log());
    let _ = std::fs::remove_dir_all(&dir);
}
