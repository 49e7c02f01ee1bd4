//! `toponav-ros2 node --rerun` (feature `rerun`): the live node's
//! recording holds what it acted on and what it knew. Sim and node over
//! loopback DDS, as in `closed_loop.rs`; the recording is read back with
//! the Rerun Python SDK where it imports (`TOPONAV_RECORD_PYTHON`, as CI
//! sets it, makes that required).
#![cfg(feature = "rerun")]

mod common;

use common::{scratch, Proc};
use std::process::Command;
use std::time::Duration;

#[test]
fn the_node_records_its_scans_commands_map_and_decisions() {
    let dir = scratch("rerun-node");
    let rrd = dir.join("node.rrd");
    let sim = Proc::spawn(
        &[
            "sim",
            "--seed",
            "1000001",
            "--domain-id",
            "173",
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
            "173",
            "--method",
            "toponav",
            "--rerun",
            rrd.to_str().unwrap(),
        ],
        dir.join("node.log"),
    );
    let done = sim.wait_event("done", Duration::from_secs(90));
    node.term();
    let status = node.wait(Duration::from_secs(20));
    assert!(
        done.is_some(),
        "the episode did not end\nnode:\n{}",
        node.log()
    );
    assert!(status.is_some_and(|s| s.success()), "node:\n{}", node.log());
    assert!(std::fs::metadata(&rrd)
        .map(|m| m.len() > 10_000)
        .unwrap_or(false));
    let required = std::env::var("TOPONAV_RECORD_PYTHON").ok();
    let py = required.clone().unwrap_or_else(|| "python3".into());
    let have = Command::new(&py)
        .args(["-c", "import rerun.experimental"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        assert!(required.is_none(), "{py} cannot import rerun");
        eprintln!("skipped the Python read-back: {py} lacks rerun-sdk");
        return;
    }
    let code = "import sys, collections\nfrom rerun.experimental import RrdReader\n\
                n = collections.Counter()\n\
                for c in RrdReader(sys.argv[1]).stream():\n    n[c.entity_path] += c.num_rows\n\
                for p in ['/odom/robot/scan', '/odom/robot', '/cmd_vel/v', '/odom/map/nodes', '/odom/decision/candidates', '/odom/goal']:\n    assert n[p] > 0, (p, n)\n\
                assert n['/odom/robot/scan'] == n['/cmd_vel/v'], n\n";
    let o = Command::new(&py)
        .args(["-c", code])
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
