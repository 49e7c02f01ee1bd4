//! End-to-end tests of the `toponav` binary: contracts, exit codes, determinism.

mod common;
use common::*;
use std::path::Path;

const TB3: &str = "crates/toponav-rosmap/tests/data/turtlebot3_world/map.yaml";

#[test]
fn map_info_json_on_turtlebot3() {
    let o = run(&["map", "info", TB3, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["width"], 384);
    assert_eq!(v["height"], 384);
    assert_eq!(v["resolution"], 0.05);
    assert_eq!(v["origin"], serde_json::json!([-10.0, -10.0, 0.0]));
    // Pinned from an independent count of the PGM bytes (254 / 0 / 205).
    assert_eq!(v["free"], 7939);
    assert_eq!(v["occupied"], 795);
    assert_eq!(v["unknown"], 138722);
}

#[test]
fn every_malformed_map_exits_2_naming_the_file() {
    let dir = root().join("crates/toponav-rosmap/tests/data/bad");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("yaml") {
            continue;
        }
        n += 1;
        for args in [
            vec!["map", "info", p.to_str().unwrap()],
            vec!["run", "--map", p.to_str().unwrap()],
        ] {
            let o = run(&args);
            assert_eq!(o.status.code(), Some(2), "{}: {}", p.display(), stderr(&o));
            let msg = stderr(&o);
            let stem = p.file_stem().unwrap().to_str().unwrap();
            assert!(msg.contains(stem), "{} not named in: {msg}", p.display());
            assert!(!msg.contains("panicked"), "{msg}");
            assert_eq!(msg.trim().lines().count(), 1, "one clear line: {msg}");
        }
    }
    assert!(n >= 20, "the corpus has {n} files");
    let o = run(&["map", "info", "no/such/map.yaml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such/map.yaml"));
}

#[test]
fn bad_configs_and_worlds_exit_2_naming_file_and_field() {
    let d = "crates/toponav-cli/tests/data/";
    for (file, field) in [
        ("bad_unknown_key.toml", "wheel_count"),
        ("bad_negative_radius.toml", "radius"),
        ("bad_type.toml", "beams"),
    ] {
        let path = format!("{d}{file}");
        let o = run(&[
            "run",
            "--config",
            &path,
            "--out",
            tmp(file).to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{file}: {}", stderr(&o));
        let msg = stderr(&o);
        assert!(msg.contains(file) && msg.contains(field), "{file}: {msg}");
    }
    for (file, field) in [
        ("bad_world_no_size.toml", "size"),
        ("bad_world_radius.toml", "circle[0].radius"),
        ("bad_world_pair_blocked.toml", "no collision-free path"),
    ] {
        let path = format!("{d}{file}");
        let o = run(&[
            "run",
            "--world",
            &path,
            "--out",
            tmp(file).to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{file}: {}", stderr(&o));
        let msg = stderr(&o);
        assert!(msg.contains(file) && msg.contains(field), "{file}: {msg}");
    }
    for args in [
        vec!["run", "--method", "nope"],
        vec!["run", "--scenario", "moon"],
        vec!["run", "--size", "-5"],
        vec!["eval", "--episodes", "0"],
        vec!["run", "--map", TB3, "--start", "1,2"],
        vec!["run", "--map", TB3, "--start", "x,y", "--goal", "1,1"],
        vec!["run", "--map", TB3, "--start=-9,-9", "--goal=0.5,0.5"],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn run_writes_the_contract_files() {
    let out = tmp("run");
    let o = run(&[
        "run",
        "--scenario",
        "terrain",
        "--seed",
        "2000001",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ep: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("episode.json")).unwrap()).unwrap();
    for k in [
        "schema",
        "success",
        "coverage",
        "time_s",
        "path_length_m",
        "collisions",
        "spl_inputs",
        "trajectory",
    ] {
        assert!(ep.get(k).is_some(), "episode.json lacks {k}");
    }
    let tm: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("topomap.json")).unwrap()).unwrap();
    assert!(tm["nodes"].is_array() && tm["edges"].is_array() && tm["schema"] == 1);
    let png = std::fs::read(out.join("episode.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let cfg = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(cfg.contains("[sim.robot]"));
    // The same seed gives the same episode.
    let out2 = tmp("run2");
    let o = run(&[
        "run",
        "--scenario",
        "terrain",
        "--seed",
        "2000001",
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    // The same seed gives the same episode and map, byte for byte.
    for f in ["episode.json", "topomap.json"] {
        let a = std::fs::read(out.join(f)).unwrap();
        let b = std::fs::read(out2.join(f)).unwrap();
        assert!(a == b, "{f} differs between two runs with the same seed");
    }
}

/// A learned method's episode and topological map repeat byte for byte
/// with the same seed (the map is not empty, so the nodes are compared).
#[test]
fn a_learned_run_repeats_byte_for_byte() {
    let dirs = [tmp("learned-run1"), tmp("learned-run2")];
    for d in &dirs {
        let o = run(&[
            "run",
            "--method",
            "toponav",
            "--scenario",
            "features",
            "--seed",
            "2000002",
            "--out",
            d.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    for f in ["episode.json", "topomap.json"] {
        let a = std::fs::read(dirs[0].join(f)).unwrap();
        let b = std::fs::read(dirs[1].join(f)).unwrap();
        assert!(a == b, "{f} differs between two runs with the same seed");
    }
    let tm: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dirs[0].join("topomap.json")).unwrap()).unwrap();
    assert!(!tm["nodes"].as_array().unwrap().is_empty());
    for d in dirs {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// Same seed and config give byte-identical results.json and episodes.csv
/// on any `--jobs` (two separate runs): a learned method (`toponav`), a
/// classical one (`dwa`) and a lifelong one with a teach traversal (`ltvn`).
#[test]
fn eval_results_do_not_depend_on_jobs() {
    let a = tmp("eval-j1");
    let b = tmp("eval-j2");
    for (dir, jobs) in [(&a, "1"), (&b, "2")] {
        let o = run(&[
            "eval",
            "--scenarios",
            "open,terrain",
            "--methods",
            "toponav,dwa,ltvn",
            "--episodes",
            "4",
            "--jobs",
            jobs,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let ra = std::fs::read(a.join("results.json")).unwrap();
    let rb = std::fs::read(b.join("results.json")).unwrap();
    assert_eq!(ra, rb, "results.json must be byte-identical for any --jobs");
    assert_eq!(
        std::fs::read(a.join("episodes.csv")).unwrap(),
        std::fs::read(b.join("episodes.csv")).unwrap()
    );
    let v: serde_json::Value = serde_json::from_slice(&ra).unwrap();
    assert_eq!(v["schema"], 1);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    for r in rows {
        for k in [
            "scenario",
            "method",
            "episodes",
            "success_rate",
            "success_rate_ci95",
            "nav_time_s",
            "trajectory_length_m",
            "coverage",
            "spl",
            "soft_spl",
            "collisions_per_episode",
        ] {
            assert!(r.get(k).is_some(), "row lacks {k}");
        }
        let sr = r["success_rate"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&sr));
    }
    let info: serde_json::Value =
        serde_json::from_slice(&std::fs::read(b.join("run_info.json")).unwrap()).unwrap();
    assert_eq!(info["jobs"], 2);
    let report = std::fs::read_to_string(a.join("REPORT.md")).unwrap();
    assert!(report.contains("paper"));
    let lines = std::fs::read_to_string(a.join("episodes.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(lines, 1 + 2 * 3 * 4);
}

#[test]
fn dwa_drives_an_l_corridor_without_touching_the_walls() {
    let out = tmp("corridor");
    let o = run(&[
        "run",
        "--world",
        "crates/toponav-cli/tests/data/corridor_world.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ep: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("episode.json")).unwrap()).unwrap();
    assert_eq!(ep["collisions"], 0, "DWA must not drive into a wall");
    assert_eq!(
        ep["success"], true,
        "DWA follows the corridor to the goal: {}",
        ep["time_s"]
    );
}

#[test]
fn heuristic_run_writes_its_map_and_a_prior_map_can_be_loaded() {
    let a = tmp("prior-a");
    let b = tmp("prior-b");
    let o = run(&[
        "run",
        "--scenario",
        "features",
        "--method",
        "toponav-heuristic",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let tm: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("topomap.json")).unwrap()).unwrap();
    let n_a = tm["nodes"].as_array().unwrap().len();
    assert!(n_a > 2, "the map holds landmarks: {n_a} nodes");
    let graphml = std::fs::read_to_string(a.join("topomap.graphml")).unwrap();
    assert!(graphml.contains("<graphml") && graphml.matches("<node ").count() == n_a);
    let ep: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("episode.json")).unwrap()).unwrap();
    for k in [
        "r_ex", "r_in", "r_sg", "r_fe", "r_ep", "r_ue", "r_p", "r_sd", "r_te", "r_ob", "total",
    ] {
        assert!(
            ep["reward_terms"][k].is_number(),
            "reward term {k} in episode.json"
        );
    }
    let o = run(&[
        "run",
        "--scenario",
        "features",
        "--pair",
        "1",
        "--method",
        "toponav-heuristic",
        "--prior-map",
        a.to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let tm: serde_json::Value =
        serde_json::from_slice(&std::fs::read(b.join("topomap.json")).unwrap()).unwrap();
    assert!(
        tm["nodes"].as_array().unwrap().len() >= n_a,
        "the prior map's nodes are kept"
    );
    let o = run(&["run", "--method", "dwa", "--prior-map", a.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "a method without a map refuses a prior map"
    );
}

#[test]
fn run_animate_writes_a_gif_and_the_same_episode() {
    let (a, b) = (tmp("anim-a"), tmp("anim-b"));
    let args = [
        "run",
        "--scenario",
        "features",
        "--method",
        "toponav-heuristic",
    ];
    let o = run(&[&args[..], &["--animate", "--out", a.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let gif = std::fs::read(a.join("episode.gif")).expect("episode.gif written");
    assert!(gif.starts_with(b"GIF89a"), "a GIF file");
    assert!(gif.len() < 4_000_000, "{} bytes", gif.len());
    let o = run(&[&args[..], &["--out", b.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!b.join("episode.gif").exists(), "no GIF without --animate");
    let ep = |d: &Path| {
        let mut v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.join("episode.json")).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("commit");
        v
    };
    assert_eq!(ep(&a), ep(&b), "--animate changes nothing in the episode");
}

#[cfg(unix)]
#[test]
fn a_closed_stdout_ends_the_program_quietly() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    // The reader goes away before the program writes (`toponav ... | head -0`).
    let mut child = bin()
        .args(["map", "info", TB3])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        o.status.success() || o.status.signal() == Some(libc::SIGPIPE),
        "{:?}: {err}",
        o.status
    );
}

#[test]
fn train_place_writes_the_model_its_sidecar_and_log_and_placenav_drives_with_it() {
    let out = tmp("train-place");
    std::fs::create_dir_all(&out).unwrap();
    let cfg = out.join("short.toml");
    std::fs::write(&cfg, "[teach]\nduration_s = 40.0\n").unwrap();
    let o = run(&[
        "train-place",
        "--out",
        out.to_str().unwrap(),
        "--seed",
        "4400",
        "--worlds",
        "1",
        "--val-worlds",
        "1",
        "--epochs",
        "2",
        "--triplets",
        "200",
        "--config",
        cfg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["place_descriptor.safetensors", "log.csv", "curve.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("place_descriptor.json")).unwrap()).unwrap();
    assert_eq!(side["training"]["tours"], 6);
    assert!(side["training"]["frames"].as_u64().unwrap() > 30);
    let recall = side["training"]["held_out_recall_at_1"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&recall), "{recall}");
    let log = std::fs::read_to_string(out.join("log.csv")).unwrap();
    assert_eq!(log.lines().count(), 3, "{log}");
    // The model it wrote drives placenav.
    let w = out.join("place_descriptor.safetensors");
    std::fs::write(
        &cfg,
        format!("[experience]\nplace_weights = {:?}\n", w.to_str().unwrap()),
    )
    .unwrap();
    let ep = out.join("ep");
    let o = run(&[
        "run",
        "--scenario",
        "open",
        "--method",
        "placenav",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        ep.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn train_distance_writes_the_model_its_sidecar_and_log() {
    let out = tmp("train-distance");
    std::fs::create_dir_all(&out).unwrap();
    let cfg = out.join("short.toml");
    std::fs::write(&cfg, "[teach]\nduration_s = 60.0\n").unwrap();
    let o = run(&[
        "train-distance",
        "--out",
        out.to_str().unwrap(),
        "--seed",
        "4400",
        "--worlds",
        "1",
        "--val-worlds",
        "1",
        "--epochs",
        "2",
        "--config",
        cfg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["temporal_distance.safetensors", "log.csv", "curve.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("temporal_distance.json")).unwrap())
            .unwrap();
    assert_eq!(side["training"]["tours"], 3);
    assert!(side["model"]["rmse_pose_s"].as_f64().unwrap() > 0.0);
    let log = std::fs::read_to_string(out.join("log.csv")).unwrap();
    assert_eq!(log.lines().count(), 3, "{log}");
    // The model it wrote drives ving.
    let w = out.join("temporal_distance.safetensors");
    std::fs::write(
        &cfg,
        format!(
            "[experience]\ndistance_weights = {:?}\n",
            w.to_str().unwrap()
        ),
    )
    .unwrap();
    let ep = out.join("ep");
    let o = run(&[
        "run",
        "--scenario",
        "open",
        "--method",
        "ving",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        ep.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&out);
}
