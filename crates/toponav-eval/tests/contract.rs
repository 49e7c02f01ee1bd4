//! The output-contract checker: files that hold pass, and each kind of
//! breach is found and named.

use serde_json::{json, Value};
use std::path::PathBuf;
use toponav_eval::contract::{check_file, check_folder};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("toponav-contract-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn good_row() -> Value {
    json!({
        "scenario": "terrain", "method": "toponav", "episodes": 10,
        "success_rate": 0.6, "success_rate_ci95": [0.31, 0.83],
        "nav_time_s": 41.5, "nav_time_s_ci95": [35.0, 48.0],
        "trajectory_length_m": 30.2, "trajectory_length_m_ci95": null,
        "coverage": 0.12, "spl": 0.41, "soft_spl": 0.5,
        "collisions_per_episode": 0.0, "timeout_rate": 0.4
    })
}

/// Problems found in a `results.json` holding `rows`.
fn results_problems(name: &str, rows: Vec<Value>) -> Vec<String> {
    let d = dir(name);
    let p = d.join("results.json");
    std::fs::write(&p, json!({"schema": 1, "rows": rows}).to_string()).unwrap();
    check_file(&p).problems
}

#[test]
fn a_row_that_holds_passes_and_a_custom_method_is_only_a_note() {
    assert!(results_problems("good", vec![good_row()]).is_empty());
    let mut row = good_row();
    row["method"] = json!("my-policy");
    row["scenario"] = json!("map:warehouse");
    let d = dir("custom");
    let p = d.join("results.json");
    std::fs::write(&p, json!({"schema": 1, "rows": [row]}).to_string()).unwrap();
    let v = check_file(&p);
    assert!(v.holds(), "{:?}", v.problems);
    assert!(
        v.notes.iter().any(|n| n.contains("my-policy")),
        "{:?}",
        v.notes
    );
}

#[test]
fn each_breach_of_a_row_is_named() {
    let cases: [(&str, Value, &str); 7] = [
        ("success_rate", json!(1.5), "success_rate = 1.5 is outside"),
        ("spl", json!(-0.1), "spl = -0.1 is outside"),
        ("nav_time_s", json!(-3.0), "nav_time_s = -3 is outside"),
        (
            "success_rate_ci95",
            json!([0.9, 0.1]),
            "success_rate_ci95 is not [lo, hi]",
        ),
        ("scenario", json!("moon"), "scenario `moon`"),
        (
            "episodes",
            json!(-1),
            "episodes is not a non-negative integer",
        ),
        ("coverage", json!("lots"), "coverage is not a number"),
    ];
    for (i, (key, value, expect)) in cases.into_iter().enumerate() {
        let mut row = good_row();
        row[key] = value;
        let problems = results_problems(&format!("bad{i}"), vec![row]);
        assert!(
            problems.iter().any(|p| p.contains(expect)),
            "{key}: {problems:?}"
        );
    }
    let mut row = good_row();
    row.as_object_mut().unwrap().remove("soft_spl");
    let problems = results_problems("missing", vec![row]);
    assert!(
        problems.iter().any(|p| p.contains("lacks soft_spl")),
        "{problems:?}"
    );
    assert!(results_problems("empty", vec![])
        .iter()
        .any(|p| p.contains("`rows` is empty")));
}

#[test]
fn bench_episode_topomap_and_schema_are_checked() {
    let d = dir("others");
    let bench = json!({"schema": 1, "machine": "2 cores", "figures": [
        {"name": "sim.steps_per_s.reference", "value": 1.0e5, "unit": "steps/s"},
        {"name": "broken", "value": null, "unit": "ms"}
    ]});
    std::fs::write(d.join("bench.json"), bench.to_string()).unwrap();
    std::fs::write(
        d.join("episode.json"),
        json!({"schema": 1, "success": true, "coverage": 0.2, "method": "dwa",
               "scenario": "open", "trajectory": []})
        .to_string(),
    )
    .unwrap();
    std::fs::write(
        d.join("topomap.json"),
        json!({"nodes": [], "edges": {}}).to_string(),
    )
    .unwrap();
    let verdicts = check_folder(&d);
    assert_eq!(verdicts.len(), 3);
    let by = |n: &str| verdicts.iter().find(|v| v.path.ends_with(n)).unwrap();
    assert!(by("bench.json").problems[0].contains("`broken`: value is not a finite number"));
    assert!(by("bench.json").notes[0].contains("map.plan_ms.nodes_100000"));
    assert!(
        by("episode.json").holds(),
        "{:?}",
        by("episode.json").problems
    );
    let topo = &by("topomap.json").problems;
    assert!(topo.iter().any(|p| p.contains("no `schema`")), "{topo:?}");
    assert!(
        topo.iter().any(|p| p.contains("no `edges` list")),
        "{topo:?}"
    );
}

#[test]
fn a_folder_without_contract_files_and_a_non_json_file_fail() {
    let d = dir("none");
    assert!(check_folder(&d)[0].problems[0].contains("holds none of"));
    std::fs::write(d.join("results.json"), "{\"schema\": 1, ").unwrap();
    assert!(check_folder(&d)[0].problems[0].starts_with("not JSON"));
}
