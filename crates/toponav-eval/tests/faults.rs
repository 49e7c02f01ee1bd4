//! Sensor faults and the stale-data rule: a frozen LiDAR stops the robot
//! (zero velocity, the agent not asked) until fresh scans return, a LiDAR
//! that stops for good keeps it stopped, and with every fault off the
//! episode is exactly the fault-free one.

use std::sync::Arc;
use toponav_eval::methods::make_agent;
use toponav_eval::runner::{episode_seed, run_episode_logged, EpisodeId};
use toponav_eval::{EpisodeRecord, TopoNavConfig};
use toponav_sim::faults::FaultConfig;
use toponav_sim::{Env, Scenario};

const WORLD_SEED: u64 = 23;

/// Runs pair 0 with `dwa`; returns the record, the events and the true
/// speed (m/s) at every step with the time.
fn run(
    faults: FaultConfig,
) -> (
    EpisodeRecord,
    Vec<toponav_core::SensorEvent>,
    Vec<(f64, f64)>,
) {
    let mut cfg = TopoNavConfig::default();
    cfg.sim.faults = faults;
    let world = Arc::new(Scenario::Open.generate(WORLD_SEED, &cfg.sim).unwrap());
    let mut env = Env::new(world, cfg.sim.clone()).unwrap();
    let mut agent = make_agent("dwa", &cfg, &toponav_eval::Models::new()).unwrap();
    let id = EpisodeId {
        scenario: "open".into(),
        world_seed: WORLD_SEED,
        pair: 0,
        episode_seed: episode_seed(WORLD_SEED, 0),
    };
    let dt = cfg.sim.robot.limits.dt;
    let mut last: Option<toponav_core::Pose2> = None;
    let mut speeds = Vec::new();
    let (rec, events) = run_episode_logged(&mut env, agent.as_mut(), &id, &mut |env, _, _, _| {
        let p = env.true_pose().unwrap();
        if let Some(l) = last {
            speeds.push((env.stats().time_s, l.position().dist(p.position()) / dt));
        }
        last = Some(p);
    })
    .unwrap();
    (rec, events, speeds)
}

#[test]
fn a_frozen_lidar_stops_the_robot_until_fresh_scans_return() {
    let (clean, ev, _) = run(FaultConfig::default());
    assert!(ev.is_empty() && clean.stale_stops == 0 && clean.success);
    let (rec, ev, speeds) = run(FaultConfig {
        lidar_freeze_s: 3.0,
        ..Default::default()
    });
    assert_eq!(rec.stale_stops, 1, "{ev:?}");
    let (stop, go) = (ev[0].time_s, ev[1].time_s);
    assert_eq!((ev[0].event, ev[0].sensors), ("stale", "scan"));
    assert_eq!(ev[1].event, "fresh");
    // Stale 0.5 s after the freeze began, fresh when it ends (3 s later).
    assert!((go - stop - 2.5).abs() < 0.15, "{stop} {go}");
    // Zero velocity while stale: the robot brakes within its acceleration
    // limits (1 s at most from full speed) and then stands still.
    let still: Vec<f64> = speeds
        .iter()
        .filter(|(t, _)| *t > stop + 1.2 && *t < go - 0.05)
        .map(|s| s.1)
        .collect();
    assert!(!still.is_empty());
    assert!(still.iter().all(|&v| v < 1e-9), "{still:?}");
    assert!(rec.success, "it drives on once fresh scans return");
    assert!(
        rec.time_s > clean.time_s,
        "{} vs {}",
        rec.time_s,
        clean.time_s
    );
}

#[test]
fn a_lidar_that_stops_for_good_keeps_the_robot_stopped() {
    let (rec, ev, speeds) = run(FaultConfig {
        lidar_stop_s: 2.0,
        ..Default::default()
    });
    assert_eq!(ev.len(), 1, "{ev:?}");
    assert!((ev[0].time_s - 2.5).abs() < 0.15);
    assert!(!rec.success && rec.timed_out && rec.collisions == 0);
    assert!(speeds.iter().filter(|(t, _)| *t > 4.0).all(|s| s.1 < 1e-9));
}

#[test]
fn faults_change_only_what_they_fault() {
    let (clean, _, _) = run(FaultConfig::default());
    // A zero-valued fault list is the fault-free episode, bit for bit.
    let (same, _, _) = run(FaultConfig::from_list(&[("lidar-dropout".into(), 0.0)]).unwrap());
    assert_eq!(same, clean);
    // Detector faults do not touch `dwa` (it ignores detections): its
    // episode stays the same because faults draw from their own stream.
    let (det, _, _) = run(FaultConfig {
        detector_fp: 2.0,
        detector_fn: 0.5,
        ..Default::default()
    });
    assert_eq!(det, clean);
    // Odometry drift does change it.
    let (drift, _, _) = run(FaultConfig {
        odom_drift: 0.05,
        ..Default::default()
    });
    assert_ne!(drift.path_length_m, clean.path_length_m);
}
