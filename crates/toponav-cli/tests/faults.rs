//! `--faults` on `run` and `eval`: the episode log lists the stale-data
//! stops, the evaluation adds a robustness table, bad fault lists exit 2.

mod common;
use common::{run, stderr, tmp};

#[test]
fn run_with_a_frozen_lidar_logs_the_stop() {
    let out = tmp("run");
    let o = run(&[
        "run",
        "--scenario",
        "features",
        "--seed",
        "2000001",
        "--method",
        "dwa",
        "--faults",
        "lidar-freeze=3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("episode.json")).unwrap()).unwrap();
    assert_eq!(e["faults"]["lidar_freeze_s"], 3.0);
    assert_eq!(e["stale_stops"], 1);
    let ev = e["sensor_events"].as_array().unwrap();
    assert_eq!(ev[0]["event"], "stale");
    assert_eq!(ev[0]["sensors"], "scan");
    assert_eq!(ev[1]["event"], "fresh");
}

#[test]
fn eval_with_faults_adds_a_robustness_table() {
    let out = tmp("eval");
    let o = run(&[
        "eval",
        "--scenarios",
        "open",
        "--methods",
        "dwa,frontier",
        "--episodes",
        "2",
        "--faults",
        "lidar-dropout=0.3,lidar-stop=3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(
        report.contains("## Robustness to sensor faults"),
        "{report}"
    );
    assert!(
        report.contains("| `lidar-dropout=0.3` | `lidar-stop=3` | `all` |"),
        "{report}"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("robustness.json")).unwrap())
            .unwrap();
    let cases = r["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    // A LiDAR that stops at 3 s: nobody arrives, nobody collides.
    for row in cases[1]["rows"].as_array().unwrap() {
        assert_eq!(row["success_rate"], 0.0, "{row}");
        assert_eq!(row["collisions_per_episode"], 0.0, "{row}");
    }
    // results.json keeps the fault-free rows.
    let res: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert!(res["rows"]
        .as_array()
        .unwrap()
        .iter()
        .all(|r| r["success_rate"] == 1.0));
}

#[test]
fn bad_fault_lists_exit_2_naming_the_flag() {
    for (f, want) in [
        ("lidar-dropout=2", "sim.faults.lidar_dropout"),
        ("sonar=1", "unknown fault `sonar`"),
        ("odom-slip", "KIND=VALUE"),
    ] {
        let o = run(&[
            "run",
            "--method",
            "dwa",
            "--faults",
            f,
            "--out",
            "/dev/null/x",
        ]);
        assert_eq!(o.status.code(), Some(2), "{f}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{f}: {}", stderr(&o));
    }
}
