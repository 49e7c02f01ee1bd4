//! End-to-end test of `toponav train`: a short h-DQN run writes its logs,
//! curve, checkpoint and best weights; `--resume` continues it; a second
//! run into the same folder without `--resume` and an unknown method are
//! refused with status 2.

mod common;
use common::*;

#[test]
fn short_training_run_checkpoints_and_resumes() {
    let d = tmp("run");
    let out = d.to_str().unwrap();
    let base = [
        "train",
        "--out",
        out,
        "--checkpoint-every",
        "500",
        "--validate-every",
        "800",
        "--validation-episodes",
        "1",
        "--scenarios",
        "open",
    ];
    let o = run(&[&base[..], &["--steps", "1000"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "train_log.csv",
        "validation.csv",
        "curve.png",
        "weights.json",
        "config.toml",
        "checkpoint/train_state.json",
        "weights",
    ] {
        assert!(d.join(f).exists(), "missing {f}");
    }
    let again = run(&[&base[..], &["--steps", "1000"]].concat());
    assert_eq!(
        again.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let o = run(&[&base[..], &["--steps", "2000", "--resume"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let st: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("checkpoint/train_state.json")).unwrap())
            .unwrap();
    assert!(st["env_steps"].as_u64().unwrap() >= 2000);
    let rows = std::fs::read_to_string(d.join("train_log.csv"))
        .unwrap()
        .lines()
        .count();
    assert!(rows >= 3, "log rows: {rows}");
    let bad = run(&[
        "train",
        "--method",
        "dwa",
        "--out",
        d.join("x").to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("not a learned method"));
    std::fs::remove_dir_all(&d).unwrap();
}
