//! The command line without DDS traffic: help, exit statuses, parameters,
//! and the map files of `--map-in`.

use std::process::Command;
use toponav_eval::TopoNavConfig;
use toponav_ros2::error::code_for;
use toponav_ros2::node::build_navigator;
use toponav_ros2::params::RosParams;

fn run(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_toponav-ros2"))
        .args(args)
        .output()
        .expect("runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn help_explains_both_subcommands() {
    let (code, out, _) = run(&["--help"]);
    assert_eq!(code, 0);
    for w in ["node", "sim", "127.0.0.1", "ROS_DOMAIN_ID", "Jazzy"] {
        assert!(out.contains(w), "--help lacks `{w}`:\n{out}");
    }
    let (code, out, _) = run(&["node", "--help"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("--map-out") && out.contains("--stale-timeout"),
        "{out}"
    );
}

#[test]
fn bad_input_exits_2_naming_the_field() {
    let (code, _, err) = run(&["node", "--stale-timeout=0", "--print-params"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("node.stale_timeout_s"), "{err}");
    let (code, _, err) = run(&["node", "--method", "nope", "--domain-id", "199"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown method"), "{err}");
    let (code, _, err) = run(&["sim", "--scenario", "moon", "--domain-id", "199"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--scenario"), "{err}");
    let (code, _, err) = run(&["node", "--params", "/nonexistent/p.toml"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("/nonexistent/p.toml"), "{err}");
    let (code, _, err) = run(&[
        "node",
        "--map-in",
        "/nonexistent/m.json",
        "--domain-id",
        "199",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("/nonexistent/m.json"), "{err}");
}

#[test]
fn print_params_gives_a_file_that_loads_back() {
    let (code, out, err) = run(&["sim", "--print-params", "--speed", "3", "--domain-id", "5"]);
    assert_eq!(code, 0, "{err}");
    let p: RosParams = toml::from_str(&out).expect("valid TOML");
    assert_eq!(p.sim.speed, 3.0);
    assert_eq!(p.dds.domain_id, Some(5));
    assert!(p.dds.loopback_only);
}

#[test]
fn a_saved_map_is_accepted_by_map_methods_and_refused_by_dwa() {
    let dir = std::env::temp_dir().join(format!("toponav-ros2-mapin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let cfg = TopoNavConfig::default();
    // A map as the node writes it: the heuristic agent's own topomap.json.
    let mut p = RosParams::default();
    p.node.method = "toponav-heuristic".into();
    p.node.use_camera = false;
    let mut nav = build_navigator(&p, &cfg).expect("navigator");
    nav.on_goal(toponav_core::Vec2::new(3.0, 0.0));
    let json = nav.summary().topomap_json.expect("a map");
    let f = dir.join("topomap.json");
    std::fs::write(&f, &json).expect("writes");
    p.node.map_in = Some(f.clone());
    build_navigator(&p, &cfg).expect("the heuristic takes the map");
    p.node.method = "toponav".into();
    build_navigator(&p, &cfg).expect("the learned agent takes the map");
    p.node.method = "dwa".into();
    let e = build_navigator(&p, &cfg).err().expect("dwa keeps no map");
    assert_eq!(code_for(&e), 2);
    assert!(e.to_string().contains("topomap.json"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
