//! Sim in the loop, pure Rust over loopback DDS: `toponav-ros2 sim` and
//! `toponav-ros2 node` as two processes on one machine.

mod common;

use common::{joined_dds_multicast, scratch, CmdVelProbe, Proc};
use std::time::{Duration, Instant};

/// The learned TopoNav agent drives the simulated robot to the goal of an
/// easy open world (pair 0 of validation seed 1000001, 10.9 m, reached in
/// 15.1 s by `toponav run --method toponav`); SIGTERM then ends the node
/// cleanly with its map saved.
#[test]
fn toponav_drives_the_sim_to_the_goal() {
    let dir = scratch("closed-loop");
    let map = dir.join("topomap.json");
    let sim = Proc::spawn(
        &[
            "sim",
            "--seed",
            "1000001",
            "--domain-id",
            "171",
            "--speed",
            "2",
            "--exit-on-done",
        ],
        dir.join("sim.log"),
    );
    let mut node = Proc::spawn(
        &[
            "node",
            "--domain-id",
            "171",
            "--method",
            "toponav",
            "--map-out",
            map.to_str().expect("utf-8 path"),
        ],
        dir.join("node.log"),
    );
    let start = sim
        .wait_event("start", Duration::from_secs(20))
        .expect("the sim starts");
    assert!(start["network"]
        .as_str()
        .is_some_and(|s| s.contains("loopback only")));
    let t = Instant::now();
    let done = sim.wait_event("done", Duration::from_secs(90));
    assert!(
        !joined_dds_multicast(),
        "no DDS multicast group may be joined"
    );
    let done = done.unwrap_or_else(|| {
        panic!(
            "the episode did not end within 90 s\nnode:\n{}\nsim:\n{}",
            node.log(),
            sim.log()
        )
    });
    assert_eq!(done["success"], true, "{done}\nnode:\n{}", node.log());
    eprintln!(
        "reached the goal: {done} ({:.1} s wall)",
        t.elapsed().as_secs_f64()
    );
    std::thread::sleep(Duration::from_millis(300));
    node.term();
    let status = node.wait(Duration::from_secs(10)).expect("the node exits");
    assert!(status.success(), "exit {status:?}\n{}", node.log());
    let log = node.log();
    // The sim ends the episode on the true pose; the node judges by odometry
    // (which drifts), so it may or may not have said "goal reached".
    assert!(log.contains("new goal"), "{log}");
    assert!(log.contains("stopped: published zero velocity"), "{log}");
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&map).expect("map saved")).expect("json");
    assert!(saved["nodes"].is_array(), "{saved}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The sim dies mid-run (SIGKILL: no goodbye): the node's scans and
/// odometry go stale and within the timeout (0.5 s) it commands zero.
#[test]
fn dwa_stops_when_the_sim_stops() {
    let dir = scratch("stale");
    let probe = CmdVelProbe::new(172);
    let mut sim = Proc::spawn(&["sim", "--domain-id", "172"], dir.join("sim.log"));
    let mut node = Proc::spawn(
        &[
            "node",
            "--domain-id",
            "172",
            "--method",
            "dwa",
            "--no-camera",
        ],
        dir.join("node.log"),
    );
    assert!(
        probe.wait_nonzero(Duration::from_secs(30)),
        "the node never drove\nnode:\n{}",
        node.log()
    );
    sim.child.kill().expect("kills the sim");
    let killed = Instant::now();
    let _ = sim.child.wait();
    let cmds = probe.collect(Duration::from_millis(1500));
    let first_zero = cmds
        .iter()
        .find(|c| c.0 > killed + Duration::from_millis(100) && c.1 == 0.0 && c.2 == 0.0)
        .map(|c| c.0.duration_since(killed));
    let last = cmds.last().map(|c| (c.1, c.2));
    assert_eq!(last, Some((0.0, 0.0)), "commands after the stop: {cmds:?}");
    let dt = first_zero.expect("a zero command after the stop");
    assert!(dt <= Duration::from_millis(1000), "zero only after {dt:?}");
    let log = node.log();
    assert!(log.contains("no /scan for 0.5 s"), "{log}");
    node.term();
    let status = node.wait(Duration::from_secs(10)).expect("the node exits");
    assert!(status.success(), "{status:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The map-based heuristic (Algorithm 2 with DWA) also drives the sim to
/// the goal.
#[test]
fn toponav_heuristic_drives_the_sim_to_the_goal() {
    let dir = scratch("heuristic");
    let sim = Proc::spawn(
        &[
            "sim",
            "--domain-id",
            "173",
            "--speed",
            "2",
            "--exit-on-done",
        ],
        dir.join("sim.log"),
    );
    let node = Proc::spawn(
        &[
            "node",
            "--domain-id",
            "173",
            "--method",
            "toponav-heuristic",
            "--no-camera",
        ],
        dir.join("node.log"),
    );
    let done = sim
        .wait_event("done", Duration::from_secs(90))
        .unwrap_or_else(|| panic!("no end within 90 s\n{}", node.log()));
    assert_eq!(done["success"], true, "{done}\n{}", node.log());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Camera frames on `/camera/image_raw` reach the learned detector in the
/// node (the one the harness plugs into the simulator): on a world with
/// landmarks the saved map holds landmark nodes.
#[test]
fn camera_frames_feed_the_learned_detector() {
    let dir = scratch("camera");
    let map = dir.join("topomap.json");
    let sim = Proc::spawn(
        &[
            "sim",
            "--domain-id",
            "174",
            "--scenario",
            "features",
            "--camera",
            "--speed",
            "2",
            "--exit-on-done",
        ],
        dir.join("sim.log"),
    );
    let mut node = Proc::spawn(
        &[
            "node",
            "--domain-id",
            "174",
            "--map-out",
            map.to_str().expect("utf-8 path"),
        ],
        dir.join("node.log"),
    );
    let done = sim
        .wait_event("done", Duration::from_secs(90))
        .unwrap_or_else(|| panic!("no end within 90 s\n{}", node.log()));
    eprintln!("features world with camera: {done}");
    node.term();
    let status = node.wait(Duration::from_secs(10)).expect("the node exits");
    assert!(status.success(), "{status:?}\n{}", node.log());
    assert!(node.log().contains("learned") || node.log().contains("detector.safetensors"));
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&map).expect("map saved")).expect("json");
    let landmarks = saved["nodes"]
        .as_array()
        .map(|n| n.iter().filter(|x| x["kind"] == "landmark").count())
        .unwrap_or(0);
    assert!(
        landmarks > 0,
        "no landmark nodes from the detector: {saved}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
