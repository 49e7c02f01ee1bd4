//! `toponav run --mcap`: the rosbag2 file holds the episode. Read back in
//! Rust (channel counts against episode.json, the first scan decoded
//! against the simulator's) and, where the Python `mcap` and
//! `mcap-ros2-support` packages are installed, with them
//! (`mcap_readback.py`: schemas, counts, one decoded LaserScan). CI sets
//! `TOPONAV_RECORD_PYTHON` to its venv, which makes the Python check
//! required there; elsewhere it is skipped with a message when missing.

mod common;
use common::*;
use std::collections::BTreeMap;
use std::process::Command;
use toponav_rosmsg::sensor_msgs::LaserScan;

/// The first scan of `toponav run --scenario features --seed S --pair 0`,
/// from the simulator directly.
fn first_scan(seed: u64) -> Vec<f32> {
    let cfg = toponav_eval::TopoNavConfig::default();
    let world = toponav_sim::scenario::Scenario::parse("features")
        .unwrap()
        .generate(seed, &cfg.sim)
        .unwrap();
    let mut env = toponav_sim::Env::new(std::sync::Arc::new(world), cfg.sim.clone()).unwrap();
    let ep = toponav_eval::runner::episode_seed(seed, 0);
    env.reset(0, ep).unwrap().scan.ranges.clone()
}

#[test]
fn mcap_bag_holds_the_episode() {
    let dir = tmp("mcap-run");
    let bag = dir.join("episode.mcap");
    let out = dir.join("run");
    let r = run(&[
        "run",
        "--scenario",
        "features",
        "--method",
        "toponav",
        "--seed",
        "1000002",
        "--out",
        out.to_str().unwrap(),
        "--mcap",
        bag.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(!dir.join("episode.mcap.partial").exists());
    let ep = read_json(&out.join("episode.json"));
    let dt = 0.1;
    let steps = (ep["time_s"].as_f64().unwrap() / dt).round() as u32;

    let bytes = std::fs::read(&bag).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let stats = summary.stats.as_ref().expect("statistics");
    let counts: BTreeMap<String, u64> = summary
        .channels
        .iter()
        .map(|(id, ch)| (ch.topic.clone(), stats.channel_message_counts[id]))
        .collect();
    // One reading at reset and one per step; a command per step but the last.
    for t in ["/scan", "/odom", "/tf"] {
        assert_eq!(counts[t], steps as u64 + 1, "{t}: {counts:?}");
    }
    assert_eq!(counts["/cmd_vel"], steps as u64);
    assert_eq!(counts["/tf_static"], 1);
    assert!(counts["/toponav/graph"] >= 2, "the map grows: {counts:?}");
    assert!(counts["/camera/image_raw"] >= 1, "toponav uses the camera");
    for ch in summary.channels.values() {
        let s = ch.schema.as_ref().expect("a schema");
        assert_eq!(
            (s.encoding.as_str(), ch.message_encoding.as_str()),
            ("ros2msg", "cdr")
        );
    }

    let want = first_scan(1000002);
    let scan_id = summary
        .channels
        .iter()
        .find(|(_, c)| c.topic == "/scan")
        .map(|(id, _)| *id)
        .unwrap();
    let first = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .find(|m| m.channel.id == scan_id)
        .unwrap();
    assert_eq!(first.log_time, 0);
    assert_eq!(&first.data[..4], &[0, 1, 0, 0], "CDR_LE encapsulation");
    let scan: LaserScan = toponav_rosmsg::cdr::from_body(&first.data[4..]).unwrap();
    assert_eq!(scan.header.frame_id, "laser");
    assert_eq!(scan.ranges.len(), want.len());
    assert!(scan
        .ranges
        .iter()
        .zip(&want)
        .all(|(a, b)| a.to_bits() == b.to_bits()));

    python_readback(&bag, &want, &counts);

    // The same seed gives the same bytes.
    let bag2 = dir.join("again.mcap");
    let r = run(&[
        "run",
        "--scenario",
        "features",
        "--method",
        "toponav",
        "--seed",
        "1000002",
        "--out",
        dir.join("run2").to_str().unwrap(),
        "--mcap",
        bag2.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(std::fs::read(&bag2).unwrap() == bytes, "deterministic bag");
}

/// Reads the bag with the Python `mcap` packages.
fn python_readback(bag: &std::path::Path, scan: &[f32], counts: &BTreeMap<String, u64>) {
    let required = std::env::var("TOPONAV_RECORD_PYTHON").ok();
    let py = required.clone().unwrap_or_else(|| "python3".into());
    let have = Command::new(&py)
        .args(["-c", "import mcap, mcap_ros2"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !have {
        assert!(
            required.is_none(),
            "TOPONAV_RECORD_PYTHON={py} cannot import mcap and mcap_ros2"
        );
        eprintln!("skipped the Python read-back: {py} lacks mcap / mcap-ros2-support");
        return;
    }
    let expect = bag.with_extension("expect.json");
    let ranges: Vec<serde_json::Value> = scan
        .iter()
        .map(|r| {
            if r.is_finite() {
                serde_json::json!(r)
            } else {
                serde_json::json!(r.to_string())
            }
        })
        .collect();
    let j = serde_json::json!({"counts": counts, "first_scan_ranges": ranges});
    std::fs::write(&expect, j.to_string()).unwrap();
    let script = root().join("crates/toponav-cli/tests/mcap_readback.py");
    let o = Command::new(&py)
        .arg(script)
        .arg(bag)
        .arg(&expect)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "mcap_readback.py failed:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A build without the `rerun` feature refuses `--rerun` as bad input,
/// saying how to build with it.
#[cfg(not(feature = "rerun"))]
#[test]
fn rerun_without_the_feature_is_bad_input() {
    let dir = tmp("no-rerun");
    let rrd = dir.join("x.rrd");
    let r = run(&[
        "run",
        "--out",
        dir.join("run").to_str().unwrap(),
        "--rerun",
        rrd.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("--features rerun"), "{}", stderr(&r));
    assert!(!rrd.exists());
}
