//! `toponav run --rerun` (feature `rerun`): the recording holds the
//! episode, recording changes nothing in it, bad paths are bad input, and
//! a viewer address nobody listens on only warns.
//!
//! The read-back uses the Rerun Python SDK (`rerun_readback.py`). CI sets
//! `TOPONAV_RECORD_PYTHON` to a venv with the README's `rerun-sdk` pin,
//! which makes it required; elsewhere it is skipped with a message when
//! `rerun` does not import.
#![cfg(feature = "rerun")]

mod common;
use common::*;
use std::process::{Command, Stdio};

fn python() -> (String, bool) {
    let required = std::env::var("TOPONAV_RECORD_PYTHON").ok();
    let py = required.clone().unwrap_or_else(|| "python3".into());
    let have = Command::new(&py)
        .args(["-c", "import rerun.experimental"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        have || required.is_none(),
        "TOPONAV_RECORD_PYTHON={py} cannot import rerun"
    );
    (py, have)
}

fn episode(
    method: &str,
    scenario: &str,
    out: &std::path::Path,
    extra: &[&str],
) -> std::process::Output {
    let mut args = vec![
        "run",
        "--scenario",
        scenario,
        "--method",
        method,
        "--seed",
        "1000002",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run(&args)
}

#[test]
fn recording_holds_the_episode_and_changes_nothing() {
    let dir = tmp("rerun-run");
    let rrd = dir.join("episode.rrd");
    let r = episode(
        "toponav",
        "features",
        &dir.join("rec"),
        &["--rerun", rrd.to_str().unwrap()],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let plain = episode("toponav", "features", &dir.join("plain"), &[]);
    assert!(plain.status.success());
    let a = std::fs::read(dir.join("rec/episode.json")).unwrap();
    let b = std::fs::read(dir.join("plain/episode.json")).unwrap();
    assert!(a == b, "recording changed the episode");
    assert!(std::fs::metadata(&rrd).unwrap().len() > 10_000);
    let (py, have) = python();
    if !have {
        eprintln!("skipped the Python read-back: {py} lacks rerun-sdk");
        return;
    }
    let script = root().join("crates/toponav-cli/tests/rerun_readback.py");
    let o = Command::new(&py)
        .arg(script)
        .arg(&rrd)
        .arg(dir.join("rec"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "rerun_readback.py failed:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_baseline_records_its_grid_and_route() {
    let dir = tmp("rerun-frontier");
    let rrd = dir.join("f.rrd");
    let r = episode(
        "frontier",
        "terrain",
        &dir.join("run"),
        &["--rerun", rrd.to_str().unwrap()],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let (py, have) = python();
    if !have {
        return;
    }
    let code = "import sys\nfrom rerun.experimental import RrdReader\n\
                seen = {c.entity_path for c in RrdReader(sys.argv[1]).stream()}\n\
                missing = {'/world/odom/grid', '/world/odom/route', '/world/robot/scan'} - seen\n\
                assert not missing, missing\n";
    let o = Command::new(&py)
        .args(["-c", code])
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn unwritable_path_is_bad_input_and_a_silent_viewer_only_warns() {
    let dir = tmp("rerun-bad");
    let r = episode(
        "dwa",
        "open",
        &dir.join("a"),
        &["--rerun", "/nonexistent-dir/x.rrd"],
    );
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("/nonexistent-dir/x.rrd"),
        "{}",
        stderr(&r)
    );
    // A port nobody listens on (bound, then released).
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("127.0.0.1:{port}");
    let r = episode("dwa", "open", &dir.join("b"), &["--rerun-connect", &addr]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("no Rerun viewer listens"),
        "{}",
        stderr(&r)
    );
    assert!(dir.join("b/episode.json").exists());
}

/// With a Rerun gRPC server listening (the Python SDK's), the episode
/// streams to it and runs to the end without a warning.
#[test]
fn streams_to_a_listening_viewer() {
    let (py, have) = python();
    if !have {
        return;
    }
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let code = format!(
        "import rerun as rr, time\nrr.init('toponav_test')\nrr.serve_grpc(grpc_port={port})\ntime.sleep(60)\n"
    );
    let mut server = Command::new(&py)
        .args(["-c", &code])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let addr = format!("127.0.0.1:{port}");
    let t0 = std::time::Instant::now();
    while std::net::TcpStream::connect(&addr).is_err() {
        assert!(t0.elapsed().as_secs() < 30, "the gRPC server did not start");
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let dir = tmp("rerun-connect");
    let r = episode(
        "toponav",
        "open",
        &dir.join("run"),
        &["--rerun-connect", &addr],
    );
    let _ = server.kill();
    let _ = server.wait();
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(!stderr(&r).contains("no Rerun viewer"), "{}", stderr(&r));
}

/// `toponav train --rerun`: one success point per training episode, one
/// validation point per round, as the run's own CSV files say.
#[test]
fn training_curves_match_the_logs() {
    let dir = tmp("rerun-train");
    let rrd = dir.join("train.rrd");
    let out = dir.join("run");
    let r = run(&[
        "train",
        "--method",
        "toponav",
        "--steps",
        "2500",
        "--validate-every",
        "1200",
        "--validation-episodes",
        "2",
        "--probe-episodes",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--rerun",
        rrd.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let (py, have) = python();
    if !have {
        return;
    }
    let lines = |f: &str| {
        std::fs::read_to_string(out.join(f))
            .unwrap()
            .lines()
            .count()
            - 1
    };
    let (episodes, rounds) = (lines("train_log.csv"), lines("validation.csv"));
    let code = "import sys, collections\nfrom rerun.experimental import RrdReader\n\
                n = collections.Counter()\n\
                for c in RrdReader(sys.argv[1]).stream():\n    n[c.entity_path] += c.num_rows\n\
                assert n['/train/success'] == int(sys.argv[2]), n\n\
                assert n['/validation/success'] == int(sys.argv[3]), n\n\
                assert n['/train/stats/meta_epsilon'] == int(sys.argv[2]), n\n\
                assert n['/probes/success'] == int(sys.argv[3]), n\n";
    let o = Command::new(&py)
        .args(["-c", code])
        .arg(&rrd)
        .arg(episodes.to_string())
        .arg(rounds.to_string())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
