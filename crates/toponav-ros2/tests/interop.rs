//! Interoperability with a DDS written elsewhere: Eclipse Cyclone DDS
//! (PyPI `cyclonedds`) plays the robot in `tests/interop/peer.py`
//! (LaserScan, Odometry and a goal under the ROS 2 names; it checks the
//! node's `/cmd_vel` and decodes its `/toponav/graph` MarkerArray).
//!
//! The pair runs inside a private network namespace (`unshare --net`, only
//! `lo`) where the machine allows it, else on the host's loopback. The
//! Python is `$TOPONAV_ROS2_PYTHON` (for example a venv's), else `python3`.
//! Skips with a message when it cannot `import cyclonedds` (CI installs it).

use std::path::Path;
use std::process::Command;

fn python() -> String {
    std::env::var("TOPONAV_ROS2_PYTHON").unwrap_or_else(|_| "python3".into())
}

fn have_cyclonedds() -> bool {
    Command::new(python())
        .args(["-c", "import cyclonedds"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

fn private_netns() -> bool {
    Command::new("unshare")
        .args(["--net", "sh", "-c", "ip link set lo up"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

#[test]
fn cyclone_dds_peer_gets_commands_then_zero_when_scans_stop() {
    if !have_cyclonedds() {
        eprintln!(
            "SKIPPED: {} cannot import cyclonedds (pip install cyclonedds); \
             the Cyclone DDS interop test did not run",
            python()
        );
        return;
    }
    let peer = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/peer.py");
    let args = [
        peer.to_str().expect("utf-8 path").to_string(),
        "--domain".into(),
        "181".into(),
        "--node".into(),
        env!("CARGO_BIN_EXE_toponav-ros2").into(),
        "--drive-s".into(),
        "6".into(),
        "--stale-s".into(),
        "2.5".into(),
    ];
    let netns = private_netns();
    let out = if netns {
        Command::new("unshare")
            .args([
                "--net",
                "sh",
                "-c",
                "ip link set lo up && exec \"$@\"",
                "sh",
            ])
            .arg(python())
            .args(&args)
            .output()
    } else {
        eprintln!("note: no private network namespace here; running on the host's loopback");
        Command::new(python()).args(&args).output()
    }
    .expect("runs the peer");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprintln!("peer (private netns: {netns}): {stdout}");
    assert!(
        out.status.success(),
        "peer failed: {:?}\nstdout: {stdout}\nstderr: {stderr}",
        out.status
    );
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).expect("one JSON line");
    assert_eq!(v["ok"], true);
    assert!(v["nonzero_while_scanning"].as_u64().unwrap_or(0) >= 3);
    assert_eq!(v["graph_goal"][2], "odom");
}
